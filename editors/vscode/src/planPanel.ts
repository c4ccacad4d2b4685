// One webview panel beside the script for the server's plan pages: each Show plan replaces its page
// rather than opening another tab.
import { randomBytes } from "node:crypto";
import * as vscode from "vscode";
import { PlanPicture, webviewPage } from "./planPage";

export class PlanPanel implements vscode.Disposable {
  private panel: vscode.WebviewPanel | undefined;

  async show(picture: PlanPicture): Promise<void> {
    const bytes = await vscode.workspace.fs.readFile(vscode.Uri.file(picture.html));
    const page = webviewPage(new TextDecoder().decode(bytes), randomBytes(16).toString("base64"));
    // the page is self-contained: the webview may read no file at all
    const options: vscode.WebviewOptions = { enableScripts: page.enableScripts, localResourceRoots: [] };
    if (this.panel) {
      this.panel.title = picture.title;
      this.panel.webview.options = options;
      this.panel.reveal(vscode.ViewColumn.Beside, true);
    } else {
      this.panel = vscode.window.createWebviewPanel(
        "mmapf-ql.plan", picture.title, { viewColumn: vscode.ViewColumn.Beside, preserveFocus: true }, options);
      this.panel.onDidDispose(() => {
        this.panel = undefined;
      });
    }
    this.panel.webview.html = page.html;
  }

  dispose(): void {
    this.panel?.dispose();
  }
}
