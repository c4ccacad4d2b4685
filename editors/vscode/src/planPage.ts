// The server's plan pages are self-contained: inline SVG, one inline style sheet, one inline script
// (mmapf_ql/picture/animate.py). A webview shows them under a policy that lets exactly those run:
// no network, no files, no other script. Nothing here needs VS Code, so node tests can check it.

/** What the server's `mmapf-ql.showPlan` command answers. */
export interface PlanPicture {
  readonly title: string;
  readonly svg: string;
  readonly html: string;
}

/** The arguments of `mmapf-ql.showPlan`: a document and the question line (0-based), or none for the plan. */
export interface ShowPlanTarget {
  readonly uri: string;
  readonly line: number | null;
}

/** A page ready for a webview, and whether the webview must run its scripts. */
export interface WebviewPage {
  readonly html: string;
  readonly enableScripts: boolean;
}

const isRecord = (value: unknown): value is Record<string, unknown> =>
  typeof value === "object" && value !== null;

/** The server's answer is checked before a file named in it is read. */
export function isPlanPicture(value: unknown): value is PlanPicture {
  return isRecord(value) && ["title", "svg", "html"].every((key) => typeof value[key] === "string");
}

/** A code lens passes the target itself; the palette and the context menu do not. */
export function isShowPlanTarget(value: unknown): value is ShowPlanTarget {
  return isRecord(value) && typeof value.uri === "string" &&
    (value.line === null || (Number.isInteger(value.line) && (value.line as number) >= 0));
}

/** Nothing may load; only the page's own style sheets and scripts, which carry the nonce, apply. */
export function contentSecurityPolicy(nonce: string, scripts: boolean): string {
  const directives = ["default-src 'none'", `style-src 'nonce-${nonce}'`];
  if (scripts) {
    directives.push(`script-src 'nonce-${nonce}'`);
  }
  return directives.join("; ");
}

// the opening tags of inline elements: a <script src=...> gets no nonce, so it cannot load
const inline = (tags: string, flags: string): RegExp => new RegExp(`<(${tags})\\b(?![^>]*\\bsrc\\s*=)`, flags);
const HEAD = /<head\b[^>]*>/i;

/** The page with the policy first in its head and the nonce on its inline elements. */
export function webviewPage(page: string, nonce: string): WebviewPage {
  const enableScripts = inline("script", "i").test(page);
  const policy = `<meta http-equiv="Content-Security-Policy" content="${contentSecurityPolicy(nonce, enableScripts)}">`;
  const tagged = page.replace(inline("script|style", "gi"), `<$1 nonce="${nonce}"`);
  const html = HEAD.test(tagged) ? tagged.replace(HEAD, (head) => head + policy) : policy + tagged;
  return { html, enableScripts };
}
