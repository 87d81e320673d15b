// Checks language-configuration.json's indentation rules against lines of RPL (node only, no
// packages): which lines indent the next one, which lines are outdented.
"use strict";

const assert = require("assert");
const path = require("path");
const fs = require("fs");

const config = JSON.parse(fs.readFileSync(path.join(__dirname, "..", "language-configuration.json"), "utf8"));
const rule = (name) => {
  const { pattern, flags } = config.indentationRules[name];
  return new RegExp(pattern, flags);
};
const increase = rule("increaseIndentPattern");
const decrease = rule("decreaseIndentPattern");

// [line, indents the next line, is outdented]
const cases = [
  [".PROGRAM pick(loc)", true, false],
  ["    IF SIG(1001) THEN", true, false],
  ["    if x > 3 then   ; lower case, with a comment", true, false],
  ["    IF n < 3 THEN 10", false, false],
  ["10  WHILE n < 3 DO", true, false],
  ["    FOR i = 1 TO 10 STEP 2", true, false],
  ["    CASE n OF", true, false],
  ["        VALUE 1, 2:", true, true],
  ["        ANY", true, true],
  ["    DO", true, false],
  ["    UNTIL n > 3", false, true],
  ["    ELSE", true, true],
  ["    END", false, true],
  ["20  END ; loop", false, true],
  [".END", false, true],
  ["    MOVE p1", false, false],
  ["    end.pos = HERE", false, false],
  ["    TYPE \"IF THEN\"", false, false],
];
let failures = 0;
for (const [line, indents, outdented] of cases) {
  const got = [increase.test(line), decrease.test(line)];
  if (got[0] !== indents || got[1] !== outdented) {
    failures += 1;
    console.error(`${JSON.stringify(line)}: indents ${got[0]} (want ${indents}), outdented ${got[1]} (want ${outdented})`);
  }
}
assert.strictEqual(config.comments.lineComment, ";");
if (failures > 0) {
  console.error(`${failures} of ${cases.length} indentation cases failed`);
  process.exit(1);
}
console.log(`indentation rules: ${cases.length} cases ok`);
