// What the extension asks VS Code for, as plain data: the command that starts the server and the
// documents it serves. Kept free of the `vscode` module so that it can be tested with node alone.

export interface Settings {
  path?: string;
  args?: string[];
}

export interface ServerCommand {
  command: string;
  args: string[];
}

/**
 * `ivpc lsp` (stdio), with the configured command and extra arguments; `${workspaceFolder}` in
 * them is the first folder of the workspace (e.g. `${workspaceFolder}/.venv/bin/ivpc`).
 */
export function serverCommand(settings: Settings, workspaceFolder?: string): ServerCommand {
  const expand = (text: string): string =>
    workspaceFolder === undefined ? text : text.split("${workspaceFolder}").join(workspaceFolder);
  const command = expand((settings.path ?? "").trim()) || "ivpc";
  const extra = Array.isArray(settings.args) ? settings.args.filter((a) => typeof a === "string").map(expand) : [];
  return { command, args: ["lsp", ...extra] };
}

export interface DocumentFilter {
  scheme: string;
  language?: string;
  pattern?: string;
}

/**
 * Mission files: .moos (plug files are .moos too) and .bhv, and TOML files, which the server
 * answers only when they are fleet files (`ivpc targ`) or `ivpc.toml`.
 */
export const DOCUMENTS: DocumentFilter[] = [
  { scheme: "file", language: "moos" },
  { scheme: "file", language: "moos-bhv" },
  { scheme: "file", pattern: "**/*.toml" },
];
