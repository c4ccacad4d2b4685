// The extension's package.json, its TypeScript source, its TextMate grammar and the server's
// Lark grammar must agree: a command or setting named in one place only is a bug.
const test = require("node:test");
const assert = require("node:assert");
const fs = require("node:fs");
const path = require("node:path");
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const root = path.join(__dirname, "..");
const read = (rel) => fs.readFileSync(path.join(root, rel), "utf8");
const manifest = JSON.parse(read("package.json"));
const source = read("src/extension.ts");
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

test("every contributed command is registered by the extension, and only those", () => {
  const contributed = contributes.commands.map((c) => c.command).sort();
  const registered = [...source.matchAll(/registerCommand\("([^"]+)"/g)].map((m) => m[1]).sort();
  assert.deepStrictEqual(registered, contributed);
  for (const item of contributes.menus.commandPalette) {
    assert.ok(contributed.includes(item.command), item.command);
  }
});

test("every setting the extension reads is contributed, and every contributed one is read", () => {
  const read = [...source.matchAll(/config\.get<[^>]+>\("([^"]+)"/g)].map((m) => `${LANGUAGE}.${m[1]}`);
  const contributed = Object.keys(contributes.configuration.properties);
  assert.deepStrictEqual([...new Set(read)].sort(), contributed.sort());
});

test("the main entry point is what tsc builds", () => {
  const tsconfig = JSON.parse(read("tsconfig.json"));
  const main = path.normalize(manifest.main);
  assert.strictEqual(main, path.join(tsconfig.compilerOptions.outDir, "extension.js"));
  assert.ok(fs.existsSync(path.join(root, main)), "run `npm run build` first");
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
  for (const [, alternatives] of lark.matchAll(/^[A-Z_]+: \/([a-z|?]+)\/i$/gm)) {
    for (const word of alternatives.split("|")) {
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
