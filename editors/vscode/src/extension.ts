// The mmapf-ql extension: starts `mmapf-ql serve` for *.mmq scripts and adds two commands.
// Everything else (hover explanations, diagnostics, completion, lenses) comes from the server.
import * as vscode from "vscode";
import {
  Executable,
  LanguageClient,
  LanguageClientOptions,
  ServerOptions,
} from "vscode-languageclient/node";

const SECTION = "mmapf-ql";
let client: LanguageClient | undefined;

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

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  context.subscriptions.push(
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
