// cases.mjs: the cases of the browser tests, small and fast. The cycle is
// the reference pump of api/examples/reference-75cc.json, its machine and
// operating point as they are there, on coarse grids ([16,8], [16,8],
// [24,9]), in 2° steps, isothermal, at least 2 and at most 6 revolutions,
// settled to 5 %: about a second of running, long enough for its progress
// to be seen moving, and a real result (checked with swashgap solve).

import { readCase } from './daemon.mjs';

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
