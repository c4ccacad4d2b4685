// The extension's package.json, its TypeScript source, its TextMate grammar and the server's
// Lark grammar must agree: a command or setting named in one place only is a bug. The vsix that
// `vsce package` makes from them is tests/test_vscode.py's part.
const test = require("node:test");
const assert = require("node:assert");
const fs = require("node:fs");
const path = require("node:path");
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const root = path.join(__dirname, "..");
const read = (rel) => fs.readFileSync(path.join(root, rel), "utf8");
const manifest = JSON.parse(read("package.json"));
const source = fs.readdirSync(path.join(root, "src")).map((name) => read(path.join("src", name))).join("\n");
const contributes = manifest.contributes;
const LANGUAGE = "mmapf-ql";

test("the language is contributed for *.mmq with a valid configuration", () => {
  const [language] = contributes.languages;
  assert.strictEqual(language.id, LANGUAGE);
  assert.deepStrictEqual(language.extensions, [".mmq"]);
  const config = JSON.parse(read(language.configuration));
  assert.strictEqual(config.comments.lineComment, "#");
  assert.ok(manifest.activationEvents.includes(`onLanguage:${LANGUAGE}`));
  assert.match(source, new RegExp(`language: "${LANGUAGE}"`));
});

test("the grammar file exists, names the contributed scope and language", () => {
  const [grammar] = contributes.grammars;
  assert.strictEqual(grammar.language, LANGUAGE);
  const file = JSON.parse(read(grammar.path));
  assert.strictEqual(file.scopeName, grammar.scopeName);
});

const constant = (name) => source.match(new RegExp(`const ${name} = "([^"]+)"`))[1];

test("every contributed command is registered by the extension or taken from the server, and only those", () => {
  const contributed = contributes.commands.map((c) => c.command).sort();
  const registered = [...source.matchAll(/registerCommand\("([^"]+)"/g)].map((m) => m[1]);
  // the language client registers the commands the server declares; the middleware adapts them
  const fromServer = [...source.matchAll(/command === (\w+) \?/g)].map((m) => constant(m[1]));
  assert.deepStrictEqual(fromServer, ["mmapf-ql.showPlan"]);
  assert.deepStrictEqual([...registered, ...fromServer].sort(), contributed);
});

test("the menus offer the commands only in mmapf-ql editors, Show plan also in the context menu", () => {
  const contributed = contributes.commands.map((c) => c.command);
  for (const [menu, items] of Object.entries(contributes.menus)) {
    for (const item of items) {
      assert.ok(contributed.includes(item.command), `${menu}: ${item.command}`);
      assert.strictEqual(item.when, `editorLangId == ${LANGUAGE}`, `${menu}: ${item.command}`);
    }
  }
  const inMenu = (menu) => contributes.menus[menu].map((item) => item.command);
  assert.ok(inMenu("commandPalette").includes("mmapf-ql.showPlan"));
  assert.deepStrictEqual(inMenu("editor/context"), ["mmapf-ql.showPlan"]);
  assert.strictEqual(contributes.commands.find((c) => c.command === "mmapf-ql.showPlan").title, "Show plan");
});

test("the extension activates with the language, which every menu entry needs", () => {
  // since VS Code 1.74 contributed commands activate an extension without onCommand events
  assert.deepStrictEqual(manifest.activationEvents, [`onLanguage:${LANGUAGE}`]);
  const [, major, minor] = manifest.engines.vscode.match(/^\^(\d+)\.(\d+)\./).map(Number);
  assert.ok(major > 1 || minor >= 74, manifest.engines.vscode);
});

test("every setting the extension reads is contributed, and every contributed one is read", () => {
  const read = [...source.matchAll(/config\.get<[^>]+>\("([^"]+)"/g)].map((m) => `${LANGUAGE}.${m[1]}`);
  const contributed = Object.keys(contributes.configuration.properties);
  assert.deepStrictEqual([...new Set(read)].sort(), contributed.sort());
});

test("the main entry point is the bundle, which vsce's prepublish step builds minified", () => {
  const outfile = (script) => path.normalize(script.match(/--outfile=(\S+)/)[1]);
  assert.strictEqual(outfile(manifest.scripts.bundle), path.normalize(manifest.main));
  assert.match(manifest.scripts["vscode:prepublish"], /npm run bundle -- --minify/);
  assert.ok(fs.existsSync(path.join(root, manifest.main)), "run `npm run build` first");
});

test("the manifest names the repository and the project's licence, whose text ships", () => {
  const pyproject = fs.readFileSync(path.join(root, "..", "..", "pyproject.toml"), "utf8");
  const [, licence] = pyproject.match(/^license = \{ text = "([^"]+)" \}$/m);
  assert.strictEqual(manifest.license, licence);
  assert.match(read("LICENSE"), new RegExp(`^${licence} License`));
  assert.match(manifest.repository.url, /^https:\/\/github\.com\/[^/]+\/[^/]+\.git$/);
});

async function loadGrammar() {
  const wasm = fs.readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm")).buffer;
  await oniguruma.loadWASM(wasm);
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async () => vsctm.parseRawGrammar(read(contributes.grammars[0].path), "grammar.json"),
  });
  return registry.loadGrammar(contributes.grammars[0].scopeName);
}

test("every keyword of the query language (grammar/mmq.lark) is highlighted", async () => {
  const lark = fs.readFileSync(path.join(root, "..", "..", "grammar", "mmq.lark"), "utf8");
  const words = [...lark.matchAll(/^[A-Z_]+: "([a-z]+)"i$/gm)].map((m) => m[1]);
  // word classes such as /agent|robot/i and /steps?/i
  for (const [, alternatives] of lark.matchAll(/^[A-Z_]+: \/([a-z|? +]+)\/i$/gm)) {
    for (const word of alternatives.split(/[| +]+/)) {
      words.push(...(word.endsWith("s?") ? [word.slice(0, -2), word.slice(0, -1)] : [word]));
    }
  }
  assert.ok(words.length > 45, `only ${words.length} keywords found in mmq.lark`);
  const grammar = await loadGrammar();
  // a word passes when one of the places it can stand in gets it a scope of its own
  const contexts = ["why does {} 1", "{} x 1", "show {}"];
  const styled = (word) => contexts.some((context) => {
    const line = context.replace("{}", word);
    const { tokens } = grammar.tokenizeLine(line, vsctm.INITIAL);
    const token = tokens.find((t) => t.startIndex === context.indexOf("{}"));
    return token !== undefined && token.scopes.length > 1;
  });
  assert.deepStrictEqual(words.filter((word) => !styled(word)), []);
});
