// Reading the JSON-lines files of ros2_listen.mjs and the fixture publisher.
import fs from "node:fs";

export function readJsonLines(file) {
  return fs
    .readFileSync(file, "utf8")
    .split("\n")
    .filter((line) => line.trim() !== "")
    .map((line, i) => {
      try {
        return JSON.parse(line);
      } catch (e) {
        throw new Error(`${file}:${i + 1}: ${e.message}`);
      }
    });
}

/// Collects failures; exit 0 when none, 1 otherwise (the checkers' exit codes).
export class Verdict {
  constructor(name) {
    this.name = name;
    this.failures = [];
  }
  check(ok, message) {
    if (!ok) this.failures.push(message);
    return ok;
  }
  finish(summary) {
    for (const f of this.failures.slice(0, 30)) process.stderr.write(`${this.name}: FAIL ${f}\n`);
    if (this.failures.length > 30) process.stderr.write(`${this.name}: ... ${this.failures.length - 30} more\n`);
    process.stdout.write(`${this.name}: ${this.failures.length === 0 ? "PASS" : "FAIL"} ${summary}\n`);
    process.exit(this.failures.length === 0 ? 0 : 1);
  }
}
