/*
 * store_sql_matrices.h: the SQL of influence matrices
 * (store_matrices.c), for store_int.h's statement table. Included by
 * store_int.h only. The data column is inserted as a zeroblob and written
 * in pieces through SQLite's blob I/O, and read the same way, so that a
 * matrix of up to 134 MB is never held in a second buffer.
 */
#ifndef SWASHGAP_STORE_SQL_MATRICES_H
#define SWASHGAP_STORE_SQL_MATRICES_H

#define MATRIX_STMTS(X)                                                        \
    X(S_MATRIX_INSERT,                                                         \
      "INSERT INTO influence_matrices (sha256, grid_kind, ni, nj, bytes, "     \
      "owner, created_ms, data) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "          \
      "zeroblob(?5)) ON CONFLICT (sha256) DO NOTHING RETURNING seq")           \
    X(S_MATRIX_FIND,                                                           \
      "SELECT seq, bytes, grid_kind, ni, nj FROM influence_matrices "          \
      "WHERE sha256 = ?1")

#endif
