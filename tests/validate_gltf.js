// Validate glTF 2.0 binary files with the Khronos glTF-Validator (npm gltf-validator):
// `node tests/validate_gltf.js NODE_MODULES FILE.glb ...` prints one JSON line per file
// with its error, warning, info and hint counts and its messages.
const path = require("path");
const fs = require("fs");
const validator = require(path.resolve(process.argv[2], "gltf-validator"));

async function main() {
  for (const file of process.argv.slice(3)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: file,
      maxIssues: 100,
    });
    const issues = report.issues;
    console.log(JSON.stringify({
      file,
      errors: issues.numErrors,
      warnings: issues.numWarnings,
      infos: issues.numInfos,
      hints: issues.numHints,
      messages: issues.messages.map((m) => `${m.code} ${m.pointer || ""}: ${m.message}`),
    }));
  }
}

main().catch((err) => {
  console.error(String(err));
  process.exit(2);
});
