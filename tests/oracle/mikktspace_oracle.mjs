// tests/oracle/mikktspace_oracle.mjs: runs the reference MikkTSpace (npm package `mikktspace`,
// a WebAssembly build of Mikkelsen's algorithm) on a file of unindexed triangle corners and
// writes its tangents, for Relief's tests to compare with (tests/oracle/mikktspace_oracle_test.cpp).
//
//   node mikktspace_oracle.mjs CORNERS.bin TANGENTS.bin
//
// CORNERS.bin (little-endian): "RMKT", uint32 corner count n (a multiple of 3), then float32
// positions[3n], normals[3n], uvs[2n]. TANGENTS.bin: float32 tangents[4n], xyz and sign w
// exactly as the reference returns them for the uvs given (no glTF sign fix: the caller
// decides). Exit code 0 on success, 2 on bad input.
import { readFileSync, writeFileSync } from 'node:fs';
import { generateTangents } from 'mikktspace';

function fail(message) {
    process.stderr.write(`mikktspace_oracle: ${message}\n`);
    process.exit(2);
}

const [input, output] = process.argv.slice(2);
if (!input || !output) fail('usage: node mikktspace_oracle.mjs CORNERS.bin TANGENTS.bin');

let bytes;
try {
    bytes = readFileSync(input);
} catch (e) {
    fail(`cannot read ${input}: ${e.message}`);
}
if (bytes.length < 8 || bytes.toString('latin1', 0, 4) !== 'RMKT') fail(`${input}: not a corner file`);
const n = bytes.readUInt32LE(4);
const expected = 8 + 4 * 8 * n;
if (n % 3 !== 0) fail(`${input}: ${n} corners is not a multiple of 3`);
if (bytes.length !== expected) fail(`${input}: ${bytes.length} bytes, expected ${expected} for ${n} corners`);

// Copy into an aligned buffer; Buffer slices of a file may start at any offset.
const floats = new Float32Array(8 * n);
new Uint8Array(floats.buffer).set(bytes.subarray(8));
const positions = floats.subarray(0, 3 * n);
const normals = floats.subarray(3 * n, 6 * n);
const uvs = floats.subarray(6 * n, 8 * n);

const tangents = generateTangents(positions, normals, uvs);
if (tangents.length !== 4 * n) fail(`the reference returned ${tangents.length} values for ${n} corners`);
writeFileSync(output, new Uint8Array(tangents.buffer, tangents.byteOffset, tangents.byteLength));
