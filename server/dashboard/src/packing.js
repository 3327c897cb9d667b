// GET /v1/results/{id}/packing: the layout of the daemon's encoder (server/http/packing.hpp),
// read as typed-array views onto the one buffer (no copy of the arrays).
const MAGIC = 'ADHPACK1';

export function decodePacking(buffer) {
  const dv = new DataView(buffer);
  const magic = String.fromCharCode(...new Uint8Array(buffer, 0, 8));
  if (magic !== MAGIC) throw new Error('not an adhpack packing (magic "' + magic + '")');
  const n = dv.getUint32(8, true);
  const header = dv.getUint32(12, true);
  if (buffer.byteLength < header + 17 * n) throw new Error('packing truncated: ' + buffer.byteLength + ' bytes for ' + n + ' spheres');
  return {
    n,
    boxSide: dv.getFloat32(16, true),
    boxHeight: dv.getFloat32(20, true),
    slabMin: dv.getFloat32(24, true),
    slabMax: dv.getFloat32(28, true),
    position: new Float32Array(buffer, header, 3 * n),
    radius: new Float32Array(buffer, header + 12 * n, n),
    z: new Uint8Array(buffer, header + 16 * n, n),
  };
}
