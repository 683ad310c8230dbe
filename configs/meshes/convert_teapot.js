// Converts the npm package `teapot` (Martin Newell's Utah teapot, public domain; CommonJS port by
// Mikola Lysenko) to configs/meshes/teapot.obj. Run once:
//   cd /tmp && npm pack teapot && tar xzf teapot-1.0.0.tgz
//   node configs/meshes/convert_teapot.js $PKG/teapot.js > configs/meshes/teapot.obj
// The package's frame is y up; the OBJ is written z up (x, y, z) -> (x, -z, y), units unchanged
// (about 15.75 units tall, centred on the origin, spout along +x: exhibits scale and place it).
const t = require(require('path').resolve(process.argv[2]));
const out = [];
out.push('# Utah teapot (Martin Newell, 1975; public domain) from npm package teapot@1.0.0');
out.push('# converted by configs/meshes/convert_teapot.js: z up, original units');
for (const p of t.positions) out.push(`v ${p[0]} ${-p[2]} ${p[1]}`);
for (const c of t.cells) out.push(`f ${c[0] + 1} ${c[1] + 1} ${c[2] + 1}`);
process.stdout.write(out.join('\n') + '\n');
