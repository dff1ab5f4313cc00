// ascii_matrix.mjs: an influence matrix file (solver/deflection.h) that
// Prism passes unchanged, for the proxy's tests (openapi_proxy.test.mjs,
// api_fuzz.test.mjs).
//
// A polar grid of 3 x 1 cells with no extra load, every byte of it ASCII
// (Prism forwards a body that is not JSON as re-encoded UTF-8 text,
// prism.mjs): each double is eight equal bytes, 0x3f... (4.8e-4) or
// 0x40... (32.5): faces increasing from r > 0, every coefficient finite,
// the diagonal positive.

export function asciiMatrix() {
    const head = Buffer.alloc(32);
    head.write('SGDEFL01', 0, 'latin1');
    head.writeUInt32LE(1, 8);     // polar
    head.writeUInt32LE(3, 12);    // ni
    head.writeUInt32LE(1, 16);    // nj
    head.writeUInt32LE(0, 20);    // extra loads
    const faces = Buffer.concat([Buffer.alloc(8, 0x3f), Buffer.alloc(8, 0x40)]);
    return Buffer.concat([head, faces, Buffer.alloc(8 * 9, 0x3f)]);
}
