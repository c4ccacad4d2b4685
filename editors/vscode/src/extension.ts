// The mmapf-ql extension: starts `mmapf-ql serve` for *.mmq scripts, adds two commands of its own
// and shows the server's plan pages. Everything else (hover explanations, diagnostics, completion,
// lenses) comes from the server.
import * as vscode from "vscode";
import {
  CodeLensRequest,
  ExecuteCommandSignature,
  Executable,
  LanguageClient,
  LanguageClientOptions,
  ServerOptions,
} from "vscode-languageclient/node";
import { isPlanPicture, isShowPlanTarget, ShowPlanTarget } from "./planPage";
import { PlanPanel } from "./planPanel";

const SECTION = "mmapf-ql";
const EXPLAIN = "mmapf-ql.explain"; // the server's lens on every question
// The server declares this command, so the language client registers it in VS Code (an extension
// of ours registering the same name would fail): the middleware below gives it its target and
// shows its answer.
const SHOW_PLAN = "mmapf-ql.showPlan";
let client: LanguageClient | undefined;
const planPanel = new PlanPanel();

/** How to start the server, from the settings: a Python interpreter wins over a command. */
export function serverExecutable(config: vscode.WorkspaceConfiguration): Executable {
  const python = config.get<string>("server.python", "").trim();
  const extra = config.get<string[]>("server.args", []);
  if (python) {
    return { command: python, args: ["-m", "mmapf_ql", "serve", ...extra] };
  }
  return { command: config.get<string>("server.command", "mmapf-ql"), args: ["serve", ...extra] };
}

async function start(context: vscode.ExtensionContext): Promise<void> {
  const config = vscode.workspace.getConfiguration(SECTION);
  const run = serverExecutable(config);
  const serverOptions: ServerOptions = { run, debug: run };
  const clientOptions: LanguageClientOptions = {
    documentSelector: [{ language: "mmapf-ql" }],
    // VS Code renders Markdown images from file: URIs, so hovers can carry the answer's picture
    initializationOptions: { pictures: config.get<boolean>("hover.pictures", true) },
    synchronize: { fileEvents: vscode.workspace.createFileSystemWatcher("**/*.{toml,lp,json,map,scen}") },
    middleware: {
      executeCommand: (command, args, next) => (command === SHOW_PLAN ? showPlan(args, next) : next(command, args)),
    },
  };
  client = new LanguageClient(SECTION, "mmapf-ql", serverOptions, clientOptions);
  try {
    await client.start();
  } catch (err) {
    vscode.window.showErrorMessage(
      `mmapf-ql: could not start the server (${run.command}): ${err}. ` +
        "Set mmapf-ql.server.command or mmapf-ql.server.python.");
  }
}

async function restart(context: vscode.ExtensionContext): Promise<void> {
  const old = client;
  client = undefined;
  if (old) {
    await old.stop();
  }
  await start(context);
}

/** Asks the server's mmapf/explain for the question under the cursor and shows the answer. */
async function explainAtCursor(): Promise<void> {
  const editor = vscode.window.activeTextEditor;
  if (!editor || editor.document.languageId !== "mmapf-ql" || !client) {
    vscode.window.showInformationMessage("mmapf-ql: open a .mmq script and put the cursor on a question.");
    return;
  }
  const line = editor.selection.active.line;
  const record = await vscode.window.withProgress(
    { location: vscode.ProgressLocation.Notification, title: "mmapf-ql: explaining", cancellable: true },
    (_progress, token) =>
      client!.sendRequest<{ outcome: string; explanation: string }>(
        "mmapf/explain", { uri: editor.document.uri.toString(), position: { line, character: 0 } }, token),
  );
  const doc = await vscode.workspace.openTextDocument({
    language: "markdown",
    content: `# ${editor.document.lineAt(line).text.trim()}\n\n**${record.outcome}**\n\n${record.explanation}\n`,
  });
  await vscode.window.showTextDocument(doc, vscode.ViewColumn.Beside, true);
}

/** A lens gives the target itself; from the palette or the menu it is the cursor's, and the
 * server's own parse says whether the cursor is on a question: it puts an Explain lens on each. */
async function showPlanTarget(args: unknown[]): Promise<ShowPlanTarget | undefined> {
  if (isShowPlanTarget(args[0])) {
    return args[0];
  }
  const editor = vscode.window.activeTextEditor;
  if (!editor || editor.document.languageId !== "mmapf-ql" || !client) {
    return undefined;
  }
  const uri = editor.document.uri.toString();
  const line = editor.selection.active.line;
  const lenses = await client.sendRequest(CodeLensRequest.type, { textDocument: { uri } });
  const onQuestion = (lenses ?? []).some((lens) => lens.command?.command === EXPLAIN && lens.range.start.line === line);
  return { uri, line: onQuestion ? line : null };
}

/** Draws the plan (or the answer to the question under the cursor) in the panel beside the script. */
async function showPlan(args: unknown[], next: ExecuteCommandSignature): Promise<void> {
  try {
    const target = await showPlanTarget(args);
    if (!target) {
      vscode.window.showInformationMessage("mmapf-ql: open a .mmq script to see its plan.");
      return;
    }
    const answer: unknown = await vscode.window.withProgress(
      { location: vscode.ProgressLocation.Notification, title: "mmapf-ql: drawing the plan" },
      async () => next(SHOW_PLAN, [target]));
    if (!isPlanPicture(answer)) {
      throw new Error(`the server answered ${JSON.stringify(answer)}, not a picture`);
    }
    await planPanel.show(answer);
  } catch (err) {
    vscode.window.showErrorMessage(`mmapf-ql: could not show the plan: ${err instanceof Error ? err.message : err}`);
  }
}

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  context.subscriptions.push(
    planPanel,
    vscode.commands.registerCommand("mmapf-ql.restartServer", () => restart(context)),
    vscode.commands.registerCommand("mmapf-ql.explainAtCursor", explainAtCursor),
    vscode.workspace.onDidChangeConfiguration((event) => {
      if (event.affectsConfiguration(SECTION)) {
        void restart(context);
      }
    }),
  );
  await start(context);
}

export async function deactivate(): Promise<void> {
  if (client) {
    await client.stop();
  }
}
