// The VS Code client of `rpl lsp`: starts the language server on stdio for RPL/V+ files and
// forwards the `rpl.*` settings (robot, cell, dry run) to it.
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function settings() {
  const config = vscode.workspace.getConfiguration("rpl");
  return {
    robot: config.get("robot"),
    cell: config.get("cell"),
    dryRun: config.get("dryRun"),
  };
}

function start(context) {
  const command = vscode.workspace.getConfiguration("rpl").get("server.path") || "rpl";
  const serverOptions = {
    command,
    args: ["lsp"],
    transport: TransportKind.stdio,
  };
  const clientOptions = {
    documentSelector: [
      { scheme: "file", language: "rpl" },
      { scheme: "untitled", language: "rpl" },
    ],
    initializationOptions: settings(),
    synchronize: {
      // The server reads the `rpl` section's changes from didChangeConfiguration.
      configurationSection: "rpl",
      fileEvents: vscode.workspace.createFileSystemWatcher("**/*.{rpl,v2,pg,RPL,V2,PG}"),
    },
  };
  client = new LanguageClient("rpl", "RPL language server", serverOptions, clientOptions);
  client.start().catch((error) => {
    vscode.window.showErrorMessage(
      `RPL: could not start \`${command} lsp\` (${error.message}). ` +
        "Install rpl (`cargo install --path .` in the RPL repository) or set rpl.server.path."
    );
  });
  context.subscriptions.push(client);
}

function activate(context) {
  start(context);
  context.subscriptions.push(
    vscode.commands.registerCommand("rpl.restartServer", async () => {
      if (client) {
        await client.stop();
      }
      start(context);
    })
  );
}

async function deactivate() {
  if (client) {
    await client.stop();
  }
}

module.exports = { activate, deactivate };
