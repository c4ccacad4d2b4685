// The node tests and tests/test_vscode.py load src/ modules that need no VS Code straight from their
// TypeScript: esbuild, the build's own bundler, compiles them in memory.
const esbuild = require("esbuild");
const Module = require("node:module");
const path = require("node:path");

const root = path.join(__dirname, "..");

/** The exports of src/<name>.ts. */
exports.loadSource = (name) => {
  const file = path.join(root, "src", `${name}.ts`);
  const [bundle] = esbuild.buildSync({
    entryPoints: [file], bundle: true, write: false, format: "cjs", platform: "node", external: ["vscode"],
  }).outputFiles;
  const loaded = new Module(file);
  loaded._compile(bundle.text, file);
  return loaded.exports;
};
