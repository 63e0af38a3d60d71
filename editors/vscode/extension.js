// Starts `tampddl lsp` for PDDL files and map manifests (YAML); everything else is the server's.
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const settings = vscode.workspace.getConfiguration("tampddl");
  const [command, ...args] = settings.get("command");
  const domain = settings.get("domain");
  client = new LanguageClient(
    "tampddl",
    "tampddl",
    { command, args },
    {
      documentSelector: [
        { scheme: "file", language: "pddl" },
        { scheme: "file", language: "yaml" },
      ],
      initializationOptions: domain ? { domain } : {},
    },
  );
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
