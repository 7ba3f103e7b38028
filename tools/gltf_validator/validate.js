#!/usr/bin/env node
// Validates one .glb with the Khronos glTF validator (pinned in package.json).
// Usage: node validate.js FILE.glb
// Prints one JSON line: {"file", "errors", "warnings", "infos", "hints", "messages": [...]}
// with the first ten error and warning messages. Exit 0 only when there are no errors and no
// warnings; 1 when there are; 2 when the file cannot be read or validated.
'use strict';
const fs = require('fs');
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.js FILE.glb');
  process.exit(2);
}
let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  console.error(`${file}: cannot read: ${e.message}`);
  process.exit(2);
}
validator.validateBytes(bytes, {
  uri: file,
  maxIssues: 100,
  // A .glb that points outside itself is not what skelseg writes: report it as an error.
  externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
}).then((report) => {
  const issues = report.issues;
  // Severity: 0 error, 1 warning, 2 info, 3 hint.
  // The first ten errors and warnings say enough; the counts cover all of them.
  const messages = issues.messages
    .filter((m) => m.severity <= 1)
    .slice(0, 10)
    .map((m) => `${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);
  console.log(JSON.stringify({
    file,
    errors: issues.numErrors,
    warnings: issues.numWarnings,
    infos: issues.numInfos,
    hints: issues.numHints,
    messages,
  }));
  process.exit(issues.numErrors === 0 && issues.numWarnings === 0 ? 0 : 1);
}, (error) => {
  console.error(`${file}: validator failed: ${error}`);
  process.exit(2);
});
