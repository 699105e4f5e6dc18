// The ivpc extension: starts `ivpc lsp` over stdio for MOOS-IvP mission files, and restarts it
// when the `ivpc.*` settings change.
import * as vscode from "vscode";
import { LanguageClient, LanguageClientOptions, ServerOptions, TransportKind } from "vscode-languageclient/node";

import { DOCUMENTS, serverCommand, Settings } from "./settings";

let client: LanguageClient | undefined;

async function start(): Promise<void> {
  const config = vscode.workspace.getConfiguration("ivpc");
  const settings: Settings = { path: config.get<string>("path"), args: config.get<string[]>("args") };
  const folder = vscode.workspace.workspaceFolders?.[0]?.uri.fsPath;
  const { command, args } = serverCommand(settings, folder);
  const serverOptions: ServerOptions = { command, args, transport: TransportKind.stdio };
  const clientOptions: LanguageClientOptions = {
    documentSelector: DOCUMENTS,
    synchronize: { fileEvents: vscode.workspace.createFileSystemWatcher("**/{*.moos,*.bhv,*.toml}") },
  };
  client = new LanguageClient("ivpc", "ivpc", serverOptions, clientOptions);
  try {
    await client.start();
  } catch (error) {
    client = undefined;
    void vscode.window.showErrorMessage(
      `ivpc: could not start '${command} ${args.join(" ")}' (${String(error)}). ` +
        "Install ivpc with its 'lsp' extra (pip install 'ivpc[lsp]') or set 'ivpc.path'.",
    );
  }
}

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration(async (event) => {
      if (event.affectsConfiguration("ivpc")) {
        await deactivate();
        await start();
      }
    }),
  );
  await start();
}

export async function deactivate(): Promise<void> {
  const running = client;
  client = undefined;
  if (running !== undefined) {
    await running.stop();
  }
}
