// Validates one .gltf or .glb file with the Khronos glTF-Validator and prints the report as JSON.
// Exit status: 0 when the report has no errors, 1 when it has errors, 2 when the file cannot be
// read or is not glTF at all. Used by tests/test_export.cpp.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.mjs FILE.gltf|FILE.glb');
  process.exit(2);
}

try {
  const bytes = await readFile(file);
  const report = await validator.validateBytes(new Uint8Array(bytes), {
    uri: path.basename(file),
    maxIssues: 100,
    // Our files are self-contained; any external reference is itself a failure.
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
  });
  console.log(JSON.stringify(report, null, 2));
  process.exit(report.issues.numErrors === 0 ? 0 : 1);
} catch (error) {
  console.error(`validate.mjs: ${error}`);
  process.exit(2);
}
