// The view in the URL fragment, so a colleague opening the link sees the same
// page: which scenario (a built-in example by name, or the text itself,
// deflated and base64url-encoded), the overrides exactly as `--set` takes
// them, and the plotted window. The fragment never reaches the server.
//
//   #scenario=sine-disturbed.toml&set=controller.i-nftsmc.F%3D5.2&t=0,5
//   #source=my.toml&text=<deflate-raw, base64url>&set=...

function toBase64Url(bytes) {
  let s = "";
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}

function fromBase64Url(text) {
  const b64 = text.replace(/-/g, "+").replace(/_/g, "/");
  const bin = atob(b64 + "===".slice((b64.length + 3) % 4));
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

async function pipe(bytes, stream) {
  const out = new Response(new Blob([bytes]).stream().pipeThrough(stream));
  return new Uint8Array(await out.arrayBuffer());
}

/** The fragment for a view: {source, text, overrides: [...], window: [t0, t1] | null, example: bool}. */
export async function encodeView(view) {
  const p = new URLSearchParams();
  if (view.example) {
    p.set("scenario", view.source);
  } else {
    p.set("source", view.source);
    const deflated = await pipe(new TextEncoder().encode(view.text), new CompressionStream("deflate-raw"));
    p.set("text", toBase64Url(deflated));
  }
  for (const o of view.overrides) p.append("set", o);
  if (view.window) p.set("t", `${view.window[0]},${view.window[1]}`);
  return "#" + p.toString();
}

/** The view a fragment holds, or null: {example?: name, source?, text?, overrides, window}. */
export async function decodeView(hash) {
  if (!hash || hash.length < 2) return null;
  const p = new URLSearchParams(hash.slice(1));
  const view = { overrides: p.getAll("set"), window: null };
  if (p.has("scenario")) {
    view.example = p.get("scenario");
  } else if (p.has("text")) {
    const bytes = await pipe(fromBase64Url(p.get("text")), new DecompressionStream("deflate-raw"));
    view.text = new TextDecoder().decode(bytes);
    view.source = p.get("source") || "link.toml";
  } else if (view.overrides.length === 0) {
    return null;
  }
  const t = (p.get("t") || "").split(",").map(Number);
  if (t.length === 2 && t.every(Number.isFinite) && t[0] < t[1]) view.window = t;
  return view;
}
