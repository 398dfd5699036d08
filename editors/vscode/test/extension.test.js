// Runs the extension's activate/deactivate against small stand-ins for the `vscode`
// module and the language client, which only exist inside the editor, to check what it
// asks the editor for: one client for `synapse` documents that runs `<serverPath> lsp`,
// an error message with a way to the setting when the server cannot start, and a
// restart when the setting changes.

'use strict';

const { test, beforeEach } = require('node:test');
const assert = require('node:assert/strict');
const Module = require('node:module');
const path = require('node:path');

const fake = {
  settings: {},
  clients: [],
  errors: [],
  commands: {},
  configListeners: [],
  startFails: false,
};

const vscodeStub = {
  workspace: {
    workspaceFolders: [{ uri: { fsPath: '/ws' } }],
    getConfiguration: (section) => ({ get: (key) => fake.settings[`${section}.${key}`] }),
    createFileSystemWatcher: (glob) => ({ glob, dispose() {} }),
    onDidChangeConfiguration: (listener) => {
      fake.configListeners.push(listener);
      return { dispose() {} };
    },
  },
  window: {
    showErrorMessage: async (message, ...actions) => {
      fake.errors.push({ message, actions });
      return undefined;
    },
  },
  commands: {
    registerCommand: (id, fn) => {
      fake.commands[id] = fn;
      return { dispose() {} };
    },
    executeCommand: async () => undefined,
  },
};

class FakeLanguageClient {
  constructor(id, name, serverOptions, clientOptions) {
    Object.assign(this, { id, name, serverOptions, clientOptions, started: false, stopped: false });
    fake.clients.push(this);
  }
  async start() {
    if (fake.startFails) throw new Error('spawn synapse ENOENT');
    this.started = true;
  }
  async stop() {
    this.stopped = true;
  }
}

const originalLoad = Module._load;
Module._load = function load(request, parent, isMain) {
  if (request === 'vscode') return vscodeStub;
  if (request === 'vscode-languageclient/node') return { LanguageClient: FakeLanguageClient, TransportKind: { stdio: 0 } };
  return originalLoad.call(this, request, parent, isMain);
};
const extension = require(path.join(__dirname, '..', 'src', 'extension.js'));
Module._load = originalLoad;

const context = () => ({ subscriptions: [] });

beforeEach(async () => {
  await extension.deactivate();
  Object.assign(fake, { settings: {}, clients: [], errors: [], commands: {}, configListeners: [], startFails: false });
});

test('activation starts one client running `synapse lsp` for synapse documents', async () => {
  const ctx = context();
  await extension.activate(ctx);
  assert.equal(fake.clients.length, 1);
  const [client] = fake.clients;
  assert.ok(client.started);
  assert.equal(client.id, 'synapse', 'the id ties the client to the synapse.trace.server setting');
  assert.deepEqual(client.serverOptions.run, { command: 'synapse', args: ['lsp'], transport: 0 });
  assert.deepEqual(
    client.clientOptions.documentSelector.map((s) => s.language),
    ['synapse', 'synapse'],
  );
  assert.equal(ctx.subscriptions.length, 2);
  await extension.deactivate();
  assert.ok(client.stopped);
});

test('the configured server path is used, relative to the workspace', async () => {
  fake.settings['synapse.serverPath'] = 'target/debug/synapse';
  await extension.activate(context());
  assert.equal(fake.clients[0].serverOptions.run.command, path.resolve('/ws', 'target/debug/synapse'));
});

test('a server that cannot start gives an error naming the command and the setting', async () => {
  fake.startFails = true;
  await extension.activate(context());
  assert.equal(fake.errors.length, 1);
  assert.match(fake.errors[0].message, /synapse lsp/);
  assert.match(fake.errors[0].message, /synapse\.serverPath/);
  assert.deepEqual(fake.errors[0].actions, ['Open Settings']);
});

test('changing synapse.serverPath restarts the server with the new command', async () => {
  await extension.activate(context());
  fake.settings['synapse.serverPath'] = '/opt/synapse';
  await fake.configListeners[0]({ affectsConfiguration: (key) => key === 'synapse.serverPath' });
  assert.equal(fake.clients.length, 2);
  assert.ok(fake.clients[0].stopped);
  assert.equal(fake.clients[1].serverOptions.run.command, '/opt/synapse');
  await fake.configListeners[0]({ affectsConfiguration: () => false });
  assert.equal(fake.clients.length, 2, 'unrelated settings leave the server alone');
});
