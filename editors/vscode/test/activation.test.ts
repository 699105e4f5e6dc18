// The extension's activation logic with `vscode` and `vscode-languageclient/node` replaced by
// recording fakes: which command it starts, for which documents, and that it stops and restarts.
import assert from "node:assert/strict";
import Module from "node:module";
import { test } from "node:test";

import { DOCUMENTS, serverCommand } from "../src/settings";

interface Started {
  id: string;
  server: { command: string; args: string[]; transport: number };
  client: { documentSelector: unknown };
  running: boolean;
}

const started: Started[] = [];
const shownErrors: string[] = [];
let settings: Record<string, unknown> = {};
let configListener: ((event: { affectsConfiguration(section: string): boolean }) => Promise<void>) | undefined;
let failStart = false;

const fakeVscode = {
  workspace: {
    workspaceFolders: [{ uri: { fsPath: "/work/missions" } }],
    getConfiguration: (section: string) => ({
      get: (key: string) => (section === "ivpc" ? settings[key] : undefined),
    }),
    createFileSystemWatcher: (pattern: string) => ({ pattern }),
    onDidChangeConfiguration: (listener: typeof configListener) => {
      configListener = listener;
      return { dispose() {} };
    },
  },
  window: { showErrorMessage: async (message: string) => void shownErrors.push(message) },
};

class FakeLanguageClient {
  record: Started;
  constructor(id: string, _name: string, server: Started["server"], client: Started["client"]) {
    this.record = { id, server, client, running: false };
    started.push(this.record);
  }
  async start(): Promise<void> {
    if (failStart) {
      throw new Error("spawn ivpc ENOENT");
    }
    this.record.running = true;
  }
  async stop(): Promise<void> {
    this.record.running = false;
  }
}

const fakeClientModule = { LanguageClient: FakeLanguageClient, TransportKind: { stdio: 0, ipc: 1 } };

// Resolve the two host modules to the fakes.
const loader = Module as unknown as { _load(request: string, parent: unknown, isMain: boolean): unknown };
const originalLoad = loader._load;
loader._load = function (request: string, parent: unknown, isMain: boolean) {
  if (request === "vscode") {
    return fakeVscode;
  }
  if (request === "vscode-languageclient/node") {
    return fakeClientModule;
  }
  return originalLoad.call(this, request, parent, isMain);
};

const extension = require("../src/extension") as typeof import("../src/extension");

function context(): { subscriptions: unknown[] } {
  return { subscriptions: [] };
}

test("serverCommand: ivpc lsp by default, the configured command and extra arguments otherwise", () => {
  assert.deepEqual(serverCommand({}), { command: "ivpc", args: ["lsp"] });
  assert.deepEqual(serverCommand({ path: "  " }), { command: "ivpc", args: ["lsp"] });
  assert.deepEqual(serverCommand({ path: ".venv/bin/ivpc", args: ["--no-semantic"] }), {
    command: ".venv/bin/ivpc",
    args: ["lsp", "--no-semantic"],
  });
  assert.deepEqual(serverCommand({ path: "${workspaceFolder}/.venv/bin/ivpc" }, "/home/me/mission"), {
    command: "/home/me/mission/.venv/bin/ivpc",
    args: ["lsp"],
  });
});

test("activate starts `ivpc lsp` over stdio for .moos, .bhv and TOML files", async () => {
  started.length = 0;
  settings = {};
  const ctx = context();
  await extension.activate(ctx as never);
  assert.equal(started.length, 1);
  assert.equal(started[0].id, "ivpc");
  assert.deepEqual(started[0].server, { command: "ivpc", args: ["lsp"], transport: 0 });
  assert.deepEqual(started[0].client.documentSelector, DOCUMENTS);
  assert.equal(started[0].running, true);
  assert.equal(ctx.subscriptions.length, 1);
  await extension.deactivate();
  assert.equal(started[0].running, false);
});

test("a change of the ivpc settings restarts the server with the new command", async () => {
  started.length = 0;
  settings = { path: "${workspaceFolder}/.venv/bin/ivpc" };
  await extension.activate(context() as never);
  assert.equal(started[0].server.command, "/work/missions/.venv/bin/ivpc");
  settings = { path: "/opt/ivpc/bin/ivpc", args: ["--no-semantic"] };
  assert.ok(configListener !== undefined);
  await configListener({ affectsConfiguration: (s: string) => s === "ivpc" });
  assert.equal(started.length, 2);
  assert.equal(started[0].running, false);
  assert.deepEqual(started[1].server, { command: "/opt/ivpc/bin/ivpc", args: ["lsp", "--no-semantic"], transport: 0 });
  assert.equal(started[1].running, true);
  await configListener({ affectsConfiguration: () => false });
  assert.equal(started.length, 2);
  await extension.deactivate();
});

test("a server that cannot start is one error message naming the command and the fix", async () => {
  started.length = 0;
  shownErrors.length = 0;
  settings = { path: "ivpc-missing" };
  failStart = true;
  try {
    await extension.activate(context() as never);
  } finally {
    failStart = false;
  }
  assert.equal(shownErrors.length, 1);
  assert.match(shownErrors[0], /ivpc-missing lsp/);
  assert.match(shownErrors[0], /pip install 'ivpc\[lsp\]'/);
  await extension.deactivate();
});
