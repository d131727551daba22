// The hsl extension: the grammar and language configuration are declared in package.json;
// this starts `hsl lsp` (the command is a setting) and connects VS Code to it.
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const config = vscode.workspace.getConfiguration("hsl");
  const [command, ...args] = config.get("server.command", ["hsl", "lsp"]);
  const robotDir = config.get("robotDir", "");
  if (robotDir) {
    args.push("--robot", robotDir);
  }
  const server = { command, args };
  client = new LanguageClient(
    "hsl",
    "hsl language server",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "hsl" }, { scheme: "untitled", language: "hsl" }] }
  );
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration((e) => {
      if (e.affectsConfiguration("hsl")) {
        vscode.window.showInformationMessage("hsl: reload the window to restart the language server with the new settings.");
      }
    })
  );
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
