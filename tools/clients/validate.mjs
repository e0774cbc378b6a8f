// Validates glTF/GLB files with the Khronos glTF-Validator; prints one JSON line per file
// ({"file", "errors", "warnings", "infos", "messages": [...]}) and exits 1 if any file has
// errors or warnings.
import fs from 'fs';
import path from 'path';
import validator from 'gltf-validator';

let bad = 0;
for (const file of process.argv.slice(2)) {
  const data = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(data, {
    uri: path.basename(file),
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.join(path.dirname(file), decodeURIComponent(uri)), (err, d) => (err ? reject(err) : resolve(new Uint8Array(d))));
      }),
  });
  const issues = report.issues;
  const messages = issues.messages.filter((m) => m.severity <= 1).map((m) => `${m.code}: ${m.message} (${m.pointer || ''})`);
  console.log(JSON.stringify({ file, errors: issues.numErrors, warnings: issues.numWarnings, infos: issues.numInfos, messages }));
  if (issues.numErrors > 0 || issues.numWarnings > 0) bad = 1;
}
process.exit(bad);
