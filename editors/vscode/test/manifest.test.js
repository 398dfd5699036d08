// Checks that package.json, the grammar and language-configuration.json agree with one
// another, the way VS Code will read them, and that the server command is built right.

'use strict';

const { test } = require('node:test');
const assert = require('node:assert/strict');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const { serverCommand } = require('../src/server');

const ROOT = path.join(__dirname, '..');
const readJson = (relative) => JSON.parse(fs.readFileSync(path.join(ROOT, relative), 'utf8'));

test('package.json contributes the synapse language, its grammar and its settings', () => {
  const manifest = readJson('package.json');
  const [language] = manifest.contributes.languages;
  assert.equal(language.id, 'synapse');
  assert.deepEqual(language.extensions, ['.syn']);
  assert.ok(fs.existsSync(path.join(ROOT, language.configuration)), 'language configuration file exists');

  const [grammar] = manifest.contributes.grammars;
  assert.equal(grammar.language, 'synapse');
  const tmLanguage = readJson(grammar.path);
  assert.equal(tmLanguage.scopeName, grammar.scopeName);

  assert.deepEqual(manifest.activationEvents, ['onLanguage:synapse']);
  assert.equal(manifest.contributes.configuration.properties['synapse.serverPath'].default, 'synapse');
  assert.ok(fs.existsSync(path.join(ROOT, manifest.main)), 'main script exists');
});

test('every grammar rule that is defined is used', () => {
  const grammar = readJson('syntaxes/synapse.tmLanguage.json');
  const text = JSON.stringify(grammar);
  for (const name of Object.keys(grammar.repository)) {
    assert.ok(text.includes(`"include":"#${name}"`), `repository rule ${name} is never included`);
  }
});

test('language configuration: indentation and doc-comment continuation patterns', () => {
  const config = readJson('language-configuration.json');
  const increase = new RegExp(config.indentationRules.increaseIndentPattern);
  const decrease = new RegExp(config.indentationRules.decreaseIndentPattern);
  assert.ok(increase.test('domain {'));
  assert.ok(increase.test('preference is_safe -> {safe, unsafe} {'));
  assert.ok(increase.test('concept between(lo: meters,'));
  assert.ok(!increase.test('preference is_safe -> {safe, unsafe}'));
  assert.ok(!increase.test('// a comment that ends with {'));
  assert.ok(decrease.test('    }'));
  assert.ok(!decrease.test('    safe when x'));

  const [doc, moduleDoc] = config.onEnterRules;
  assert.ok(new RegExp(doc.beforeText).test('    /// documents the next concept'));
  assert.ok(!new RegExp(doc.beforeText).test('//// a banner'));
  assert.equal(doc.action.appendText, '/// ');
  assert.ok(new RegExp(moduleDoc.beforeText).test('//! the module'));

  // A hole is one word, so double-click and the server's word ranges take `?d_person` whole.
  const word = new RegExp(config.wordPattern, 'g');
  assert.deepEqual('x > ?d_person and ?'.match(word), ['x', '?d_person', 'and', '?']);
});

test('server command: `synapse lsp` by default, paths resolved sensibly', () => {
  assert.deepEqual(serverCommand(undefined, '/ws'), { command: 'synapse', args: ['lsp'] });
  assert.deepEqual(serverCommand('  ', '/ws'), { command: 'synapse', args: ['lsp'] });
  assert.deepEqual(serverCommand('synapse-dev', '/ws'), { command: 'synapse-dev', args: ['lsp'] });
  assert.equal(serverCommand('target/debug/synapse', '/ws').command, path.resolve('/ws', 'target/debug/synapse'));
  assert.equal(serverCommand('/opt/synapse/bin/synapse', '/ws').command, '/opt/synapse/bin/synapse');
  assert.equal(serverCommand('~/bin/synapse', '/ws').command, path.join(os.homedir(), 'bin/synapse'));
  assert.equal(serverCommand('target/debug/synapse', undefined).command, 'target/debug/synapse');
});
