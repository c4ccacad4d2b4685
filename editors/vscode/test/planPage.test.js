// src/planPage.ts: the page the webview shows and the checks on what the server sends. A real page
// under this policy in a real browser is tests/test_vscode.py's part.
const test = require("node:test");
const assert = require("node:assert");
const { loadSource } = require("./source");

const { webviewPage, contentSecurityPolicy, isPlanPicture, isShowPlanTarget } = loadSource("planPage");
const NONCE = "bm9uY2U=";
const PAGE = `<!DOCTYPE html>
<html><head>
<meta charset="utf-8"><title>a plan</title>
<style>body { margin: 0 }</style>
</head><body><svg><rect width="1" height="1"/></svg>
<script>show(0);</script>
<script src="https://example.com/x.js"></script>
</body></html>`;

const policyOf = (html) => html.match(/http-equiv="Content-Security-Policy" content="([^"]+)"/)[1];

test("the policy is the first thing in the head: nothing loads, only the nonce's elements apply", () => {
  const { html, enableScripts } = webviewPage(PAGE, NONCE);
  assert.ok(enableScripts);
  assert.match(html, /<head><meta http-equiv="Content-Security-Policy"/);
  assert.deepStrictEqual(policyOf(html).split("; "),
    ["default-src 'none'", `style-src 'nonce-${NONCE}'`, `script-src 'nonce-${NONCE}'`]);
  assert.match(html, new RegExp(`<style nonce="${NONCE}">body`));
  assert.match(html, new RegExp(`<script nonce="${NONCE}">show\\(0\\);`));
});

test("a script that would load from elsewhere gets no nonce", () => {
  const { html } = webviewPage(PAGE, NONCE);
  assert.match(html, /<script src="https:\/\/example.com\/x.js">/);
});

test("a page without scripts gets a webview that runs none", () => {
  const still = PAGE.replace(/<script[^]*?<\/script>\n?/g, "");
  const { html, enableScripts } = webviewPage(still, NONCE);
  assert.strictEqual(enableScripts, false);
  assert.strictEqual(policyOf(html), contentSecurityPolicy(NONCE, false));
  assert.doesNotMatch(policyOf(html), /script-src/);
});

test("a page without a head still gets the policy before everything else", () => {
  const { html } = webviewPage("<svg></svg>", NONCE);
  assert.ok(html.startsWith('<meta http-equiv="Content-Security-Policy"'));
  assert.ok(html.endsWith("<svg></svg>"));
});

test("the server's answer must name its title and files", () => {
  assert.ok(isPlanPicture({ title: "plan", svg: "/tmp/p.svg", html: "/tmp/p.html" }));
  for (const bad of [null, "plan", { title: "plan", svg: "/tmp/p.svg" }, { title: 1, svg: "a", html: "b" }]) {
    assert.strictEqual(isPlanPicture(bad), false, JSON.stringify(bad));
  }
});

test("a target is a document and a question line, or null for the plan", () => {
  assert.ok(isShowPlanTarget({ uri: "file:///a.mmq", line: 3 }));
  assert.ok(isShowPlanTarget({ uri: "file:///a.mmq", line: null }));
  for (const bad of [undefined, { uri: "file:///a.mmq" }, { uri: "file:///a.mmq", line: -1 },
    { uri: "file:///a.mmq", line: 1.5 }, { line: 3 }]) {
    assert.strictEqual(isShowPlanTarget(bad), false, JSON.stringify(bad));
  }
});
