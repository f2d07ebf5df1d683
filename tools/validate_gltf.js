// Validates glTF/GLB files with the Khronos glTF-Validator (npm package gltf-validator).
// Usage: node tools/validate_gltf.js FILE... ; prints each report's summary and every
// message, exits 1 when any file has errors or warnings (infos and hints are printed only),
// 2 when the validator cannot be loaded or a file cannot be read.
const fs = require('fs');
const path = require('path');
let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('validate_gltf: npm package gltf-validator not found (run tools/setup.sh): ' + e.message);
  process.exit(2);
}
(async () => {
  let failed = false;
  for (const file of process.argv.slice(2)) {
    let bytes;
    try { bytes = new Uint8Array(fs.readFileSync(file)); } catch (e) {
      console.error(`validate_gltf: ${file}: ${e.message}`); process.exit(2);
    }
    const report = await validator.validateBytes(bytes, {uri: path.basename(file), maxIssues: 0,
                                                          writeTimestamp: false});
    const i = report.issues;
    console.log(`${file}: validator ${report.validatorVersion}: ${i.numErrors} errors, ` +
                `${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
    const names = ['error', 'warning', 'info', 'hint'];
    for (const m of i.messages) console.log(`  ${names[m.severity]} ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (i.numErrors > 0 || i.numWarnings > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
})().catch((e) => { console.error('validate_gltf: ' + e); process.exit(2); });
