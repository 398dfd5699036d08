// The VS Code side of synapse: starts `synapse lsp` over stdio for `.syn` files and
// restarts it when `synapse.serverPath` changes. Highlighting comes from the TextMate
// grammar alone, so it works even when no server is installed.

'use strict';

const vscode = require('vscode');
const { LanguageClient, TransportKind } = require('vscode-languageclient/node');
const { serverCommand } = require('./server');

const CLIENT_ID = 'synapse';
const CLIENT_NAME = 'Synapse Language Server';

/** @type {LanguageClient | undefined} */
let client;

function workspaceRoot() {
  const folders = vscode.workspace.workspaceFolders;
  return folders && folders.length > 0 ? folders[0].uri.fsPath : undefined;
}

function createClient() {
  const configured = vscode.workspace.getConfiguration('synapse').get('serverPath');
  const { command, args } = serverCommand(configured, workspaceRoot());
  const executable = { command, args, transport: TransportKind.stdio };
  const serverOptions = { run: executable, debug: executable };
  const clientOptions = {
    documentSelector: [
      { scheme: 'file', language: 'synapse' },
      { scheme: 'untitled', language: 'synapse' },
    ],
    synchronize: {
      // Imports make one file's diagnostics depend on others on disk.
      fileEvents: vscode.workspace.createFileSystemWatcher('**/*.syn'),
    },
  };
  return { client: new LanguageClient(CLIENT_ID, CLIENT_NAME, serverOptions, clientOptions), command };
}

async function startClient() {
  const created = createClient();
  client = created.client;
  try {
    await client.start();
  } catch (error) {
    // A missing binary is the common case; say what was run and where to change it,
    // instead of leaving the editor with a silent, half-working extension.
    client = undefined;
    const message = error && error.message ? error.message : String(error);
    const choice = await vscode.window.showErrorMessage(
      `Could not start the synapse language server (\`${created.command} lsp\`): ${message}. ` +
        'Install synapse or set "synapse.serverPath".',
      'Open Settings',
    );
    if (choice === 'Open Settings') {
      await vscode.commands.executeCommand('workbench.action.openSettings', 'synapse.serverPath');
    }
  }
}

async function stopClient() {
  const running = client;
  client = undefined;
  if (running) {
    await running.stop();
  }
}

async function restartClient() {
  await stopClient();
  await startClient();
}

async function activate(context) {
  context.subscriptions.push(
    vscode.commands.registerCommand('synapse.restartServer', restartClient),
    vscode.workspace.onDidChangeConfiguration((event) => {
      if (event.affectsConfiguration('synapse.serverPath')) {
        return restartClient();
      }
      return undefined;
    }),
  );
  await startClient();
}

function deactivate() {
  return stopClient();
}

module.exports = { activate, deactivate };
