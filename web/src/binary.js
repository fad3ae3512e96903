// The binary answer of POST /api/simulate (docs/serve.md, "Binary answers",
// version 1): "EOSB", the version (uint16 LE), the element size (uint16 LE,
// 4 or 8), the header's length H (uint32 LE), H bytes of JSON (the answer
// without its arrays; "binary": {version, dtype, length, arrays}), then each
// array of "arrays" in that order, `length` little-endian values from byte
// 12 + H (a multiple of 8). NaN stands where the JSON answer has null.

export const BINARY_VERSION = 1;
const littleEndian = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

/** A column with NaN as uPlot wants it (null is a gap); the typed array itself when it has none. */
function withGaps(a) {
  for (let i = 0; i < a.length; i++) if (a[i] !== a[i]) return Array.from(a, (x) => (x === x ? x : null));
  return a;
}

/** "t_s" or "controllers[2].theta_rad": puts `value` there in the header. */
function place(header, name, value) {
  const m = /^controllers\[(\d+)\]\.(\w+)$/.exec(name);
  if (m) header.controllers[Number(m[1])][m[2]] = value;
  else header[name] = value;
}

/** The answer as the JSON one reads (typed arrays for the columns), from its bytes. */
export function decodeAnswer(buf) {
  const view = new DataView(buf);
  const magic = String.fromCharCode(...new Uint8Array(buf, 0, 4));
  if (magic !== "EOSB") throw new Error(`not a binary eostab answer (starts "${magic}")`);
  const version = view.getUint16(4, true);
  if (version !== BINARY_VERSION) throw new Error(`binary answer version ${version}, this page reads ${BINARY_VERSION}`);
  const elem = view.getUint16(6, true);
  const h = view.getUint32(8, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 12, h)));
  const { length, arrays } = header.binary;
  let offset = 12 + h;
  for (const name of arrays) {
    let a;
    if (littleEndian) a = elem === 8 ? new Float64Array(buf, offset, length) : new Float32Array(buf, offset, length);
    else {
      a = new Float64Array(length);
      for (let i = 0; i < length; i++)
        a[i] = elem === 8 ? view.getFloat64(offset + i * 8, true) : view.getFloat32(offset + i * 4, true);
    }
    place(header, name, withGaps(a));
    offset += length * elem;
  }
  return header;
}
