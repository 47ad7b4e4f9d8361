// Validate glTF/GLB files with the Khronos glTF-Validator (npm package gltf-validator).
//
//   node scripts/validate-gltf.mjs NODE_MODULES_DIR FILE...
//
// NODE_MODULES_DIR is the node_modules folder gltf-validator was installed into (.ci/run
// puts it outside the repository and passes it as SIDM_GLTF_VALIDATOR). External
// resources (.bin buffers, images) are read relative to each file. Prints, per file, one
// summary line `FILE: errors=E warnings=W infos=I hints=H` and one line per message;
// exits 1 when any file has an error, 2 on a usage or I/O problem.
import { createRequire } from 'node:module';
import fs from 'node:fs/promises';
import path from 'node:path';

const [modules, ...files] = process.argv.slice(2);
if (!modules || files.length === 0) {
  console.error('usage: validate-gltf.mjs NODE_MODULES_DIR FILE...');
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(modules), 'sidm-loader.js'));
const validator = require('gltf-validator');
const severity = ['error', 'warning', 'info', 'hint'];

let failed = false;
for (const file of files) {
  const full = path.resolve(file);
  let bytes;
  try {
    bytes = new Uint8Array(await fs.readFile(full));
  } catch (e) {
    console.error(`${file}: cannot read: ${e.message}`);
    process.exit(2);
  }
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(full),
    maxIssues: 0,
    externalResourceFunction: async (uri) =>
      new Uint8Array(await fs.readFile(path.resolve(path.dirname(full), decodeURIComponent(uri)))),
  });
  const i = report.issues;
  console.log(
    `${file}: errors=${i.numErrors} warnings=${i.numWarnings} infos=${i.numInfos} hints=${i.numHints}` +
      ` (validator ${report.validatorVersion})`,
  );
  for (const m of i.messages) {
    console.log(`  ${severity[m.severity] ?? m.severity} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
  }
  failed ||= i.numErrors > 0;
}
process.exit(failed ? 1 : 0);
