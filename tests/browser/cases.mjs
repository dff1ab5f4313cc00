// cases.mjs: the cases of the browser tests, small and fast. The cycle is
// the reference pump of api/examples/reference-75cc.json, its machine and
// operating point as they are there, on coarse grids ([16,8], [16,8],
// [24,9]), in 2° steps, isothermal, at least 2 and at most 6 revolutions,
// settled to 5 %: about a second of running, long enough for its progress
// to be seen moving, and a real result (checked with swashgap solve).
// The block gap and the slipper gap come with finite-element influence
// matrix files of their grids.

import { execFileSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { BIN, readCase } from './daemon.mjs';

export function smallCycle(changes = () => {}) {
    const c = readCase('api/examples/reference-75cc.json');
    c.name = 'small cycle: the reference pump on coarse grids';
    Object.assign(c.numerics, {
        thermal: false,
        grid: { piston: [16, 8], slipper: [16, 8], block: [24, 9] },
        step_deg: 2, revolutions: 2, max_revolutions: 6,
        periodic_tolerance: 0.05, fields_every_deg: 30,
    });
    changes(c);
    return c;
}

// The piston gap of api/examples/gap-piston.json on a grid of ni x nj.
export function pistonGap(ni, nj) {
    const c = readCase('api/examples/gap-piston.json');
    c.name = `piston gap at ${ni} x ${nj} cells`;
    c.numerics.grid = { piston: [ni, nj] };
    return c;
}

// The slipper gap of api/examples/gap-slipper.json with its faces elastic
// (machine.deformation on): the job has a deflection field.
export function elasticSlipperGap() {
    const c = readCase('api/examples/gap-slipper.json');
    c.name = 'slipper gap, elastic faces';
    c.machine.deformation = { enabled: true };
    return c;
}

// The block gap of api/examples/gap-block.json on a grid of ni x nj.
export function blockGap(ni, nj) {
    const c = readCase('api/examples/gap-block.json');
    c.name = `block gap at ${ni} x ${nj} cells`;
    c.numerics.grid = { block: [ni, nj] };
    return c;
}

// A finite-element influence matrix file for case c's grid of part
// ('block' or 'slipper') (solver/deflection.h: "SGDEFL01", kind, ni, nj,
// the extra loads m, radius, the nj + 1 faces across, the n x n
// coefficients, the m x n of the extra loads, little-endian): the grid
// and its faces as `swashgap solve` reports them for c, every cell
// deflecting by k_m_Pa per Pa on itself and not at all elsewhere, and by
// u_m_Pa per Pa of each extra load (a slipper's file has 1, its pocket's
// column; a block's 0). Written to file; returns its bytes.
export function writeMatrix(c, part, file,
                            { k_m_Pa = 2e-15, extra = 0,
                              u_m_Pa = 2e-16 } = {}) {
    const out = execFileSync(BIN, ['solve', '-', '--no-fields'],
                             { input: JSON.stringify(c), encoding: 'utf8' });
    const g = JSON.parse(out).grid[part];
    const n = g.ni * g.nj, head = 32 + 8 * (g.nj + 1);
    const b = Buffer.alloc(head + 8 * n * n + 8 * extra * n);
    b.write('SGDEFL01', 0, 'latin1');
    b.writeUInt32LE(g.kind === 'polar' ? 1 : 0, 8);
    b.writeUInt32LE(g.ni, 12);
    b.writeUInt32LE(g.nj, 16);
    b.writeUInt32LE(extra, 20);
    b.writeDoubleLE(g.radius_m || 0, 24);
    g.s_face_m.forEach((s, j) => b.writeDoubleLE(s, 32 + 8 * j));
    for (let i = 0; i < n; i++)
        b.writeDoubleLE(k_m_Pa, head + 8 * (i * n + i));
    for (let i = 0; i < extra * n; i++)
        b.writeDoubleLE(u_m_Pa, head + 8 * n * n + 8 * i);
    writeFileSync(file, b);
    return b;
}
