-- 0004_influence_matrices.sql: the finite-element influence matrices that
-- cases name for their block gap (machine/deformation/block_matrix_sha256,
-- docs/service.md "Influence matrices"), each stored once under the
-- SHA-256 of its file (solver/deflection.h's format), with the grid its
-- header describes. A matrix is never changed or deleted: a stored case
-- that names one must be able to run again.
CREATE TABLE influence_matrices (
    seq INTEGER PRIMARY KEY,
    sha256 TEXT NOT NULL UNIQUE
        CHECK (length(sha256) = 64 AND sha256 NOT GLOB '*[^0-9a-f]*'),
    grid_kind INTEGER NOT NULL CHECK (grid_kind IN (0, 1)),
    ni INTEGER NOT NULL CHECK (ni >= 3),
    nj INTEGER NOT NULL CHECK (nj >= 1),
    bytes INTEGER NOT NULL,
    owner TEXT NOT NULL,
    created_ms INTEGER NOT NULL,
    -- last, so that reading the other columns skips its overflow pages
    data BLOB NOT NULL CHECK (length(data) = bytes)
) STRICT;

CREATE TRIGGER influence_matrices_immutable_u BEFORE UPDATE
    ON influence_matrices
BEGIN
    SELECT RAISE(ABORT, 'influence matrices are immutable');
END;
CREATE TRIGGER influence_matrices_immutable_d BEFORE DELETE
    ON influence_matrices
BEGIN
    SELECT RAISE(ABORT, 'influence matrices are never deleted');
END;
