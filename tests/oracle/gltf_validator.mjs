// tests/oracle/gltf_validator.mjs: runs the Khronos glTF validator (npm `gltf-validator`) on a
// .gltf or .glb file and prints its issue counts as one JSON line, for Relief's tests
// (tests/oracle/gltf_validator_test.cpp):
//
//   node gltf_validator.mjs MODEL.gltf
//   -> {"errors": 0, "warnings": 1, "infos": 2, "hints": 0, "messages": [...]}
//
// External resources (buffers, images) are read from the model's folder. Exit code 0 when the
// report was produced (whatever it says), 2 when the file cannot be read or validated.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

function fail(message) {
    process.stderr.write(`gltf_validator: ${message}\n`);
    process.exit(2);
}

const [file] = process.argv.slice(2);
if (!file) fail('usage: node gltf_validator.mjs MODEL.gltf');

let bytes;
try {
    bytes = new Uint8Array(await readFile(file));
} catch (e) {
    fail(`cannot read ${file}: ${e.message}`);
}
const folder = path.dirname(file);
try {
    const report = await validator.validateBytes(bytes, {
        uri: path.basename(file),
        maxIssues: 100,
        externalResourceFunction: (uri) =>
            readFile(path.resolve(folder, decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
    });
    const messages = report.issues.messages.map((m) => `${m.severity} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
    process.stdout.write(JSON.stringify({
        errors: report.issues.numErrors,
        warnings: report.issues.numWarnings,
        infos: report.issues.numInfos,
        hints: report.issues.numHints,
        messages,
    }) + '\n');
} catch (e) {
    fail(`${file}: ${e.message ?? e}`);
}
