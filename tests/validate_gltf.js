#!/usr/bin/env node
// Validates glTF/GLB files with the Khronos glTF-Validator.
//
//   node tests/validate_gltf.js FILE...
//
// Prints one line per file with the counts of errors, warnings, infos and
// hints, then one indented line per error and warning. Exit status: 0 if every
// file has zero errors, 1 if any file has errors or cannot be read, 2 if the
// validator is not installed or no file was given. A missing validator is a
// failure, not a skip: the suite promises that every written file is checked.
//
// The validator is the npm package gltf-validator, looked up at
// $SHELLMORPH_GLTF_VALIDATOR (its directory) or else at
// PROJECT/.tools/node_modules/gltf-validator, where scripts/install-deps.sh
// installs it.
'use strict';

const fs = require('fs');
const path = require('path');

const SEVERITY = ['error', 'warning', 'info', 'hint'];

function loadValidator() {
  const location = process.env.SHELLMORPH_GLTF_VALIDATOR ||
      path.join(__dirname, '..', '.tools', 'node_modules', 'gltf-validator');
  try {
    return require(path.resolve(location));
  } catch (error) {
    console.error(`validate_gltf: the glTF-Validator is not installed at ${location} ` +
                  `(${error.code || error.message}); run scripts/install-deps.sh ` +
                  'or set SHELLMORPH_GLTF_VALIDATOR to the gltf-validator package directory');
    process.exit(2);
  }
}

// Resolves external URIs (a .gltf with a separate .bin) next to the file.
function externalResourceLoader(file) {
  return (uri) => fs.promises.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)));
}

function plural(count, word) {
  return `${count} ${word}${count === 1 ? '' : 's'}`;
}

// Validates one file; prints its report; resolves to true if it has no errors.
async function validateFile(validator, file) {
  let bytes;
  try {
    bytes = fs.readFileSync(file);
  } catch (error) {
    console.log(`${file}: cannot read (${error.message})`);
    return false;
  }
  let report;
  try {
    report = await validator.validateBytes(new Uint8Array(bytes), {
      uri: path.basename(file),
      maxIssues: 0,  // unlimited
      writeTimestamp: false,
      externalResourceFunction: externalResourceLoader(file),
    });
  } catch (error) {
    console.log(`${file}: not glTF or GLB (${error})`);
    return false;
  }
  const issues = report.issues;
  console.log(`${file}: ${plural(issues.numErrors, 'error')}, ${plural(issues.numWarnings, 'warning')}, ` +
              `${plural(issues.numInfos, 'info')}, ${plural(issues.numHints, 'hint')}`);
  for (const message of issues.messages) {
    if (message.severity > 1) continue;
    const where = message.pointer !== undefined ? message.pointer :
        message.offset !== undefined ? `byte ${message.offset}` : '';
    console.log(`  ${SEVERITY[message.severity]} ${message.code}${where ? ' at ' + where : ''}: ` +
                `${message.message}`);
  }
  return issues.numErrors === 0;
}

async function main() {
  const files = process.argv.slice(2);
  if (files.length === 0) {
    console.error('usage: node tests/validate_gltf.js FILE...');
    process.exit(2);
  }
  const validator = loadValidator();
  let allValid = true;
  for (const file of files) {
    allValid = (await validateFile(validator, file)) && allValid;
  }
  process.exit(allValid ? 0 : 1);
}

main();
