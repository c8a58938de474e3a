#!/usr/bin/env node
// Runs the Khronos glTF validator (installed into tools/ by scripts/setup) on
// each file given; prints every error and warning and exits 1 when any file
// has an error, 77 when the validator is not installed.
'use strict';
const fs = require('fs');
const path = require('path');

let validator;
try {
    validator = require(path.join(__dirname, '..', 'tools', 'node_modules', 'gltf-validator'));
} catch (e) {
    console.log('gltf-validator not installed (run scripts/setup)');
    process.exit(77);
}

async function validate(file) {
    const dir = path.dirname(file);
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
        uri: path.basename(file),
        maxIssues: 100,
        externalResourceFunction: (uri) => new Promise((resolve, reject) => {
            fs.readFile(path.join(dir, decodeURIComponent(uri)), (err, data) =>
                err ? reject(err.toString()) : resolve(new Uint8Array(data)));
        }),
    });
    const issues = report.issues;
    let shown = 0;
    for (const m of issues.messages) {
        if (m.severity > 1) continue; // 0 error, 1 warning; infos and hints are not reported
        if (++shown > 10) break;
        console.log(`${file}: ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer || '-'}: ${m.message}`);
    }
    if (issues.numErrors || issues.numWarnings)
        console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings`);
    return issues.numErrors;
}

(async () => {
    let errors = 0;
    for (const file of process.argv.slice(2)) {
        try {
            errors += await validate(file);
        } catch (e) {
            console.log(`${file}: validator failed: ${e}`);
            errors++;
        }
    }
    process.exit(errors > 0 ? 1 : 0);
})();
