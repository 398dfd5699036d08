// How the extension finds and starts the language server, kept free of the `vscode`
// module so that node can test it without an editor.

'use strict';

const path = require('node:path');
const os = require('node:os');

const DEFAULT_SERVER_PATH = 'synapse';

/**
 * The command that starts `synapse lsp` over stdio.
 *
 * `configured` is the `synapse.serverPath` setting. A bare name (`synapse`) is looked
 * up on PATH by the operating system; `~` expands to the home directory; a relative
 * path with a directory part (`target/debug/synapse`) is taken relative to the first
 * workspace folder, which is what someone building synapse from source means by it.
 */
function serverCommand(configured, workspaceRoot) {
  let command = typeof configured === 'string' ? configured.trim() : '';
  if (command === '') command = DEFAULT_SERVER_PATH;
  if (command === '~' || command.startsWith('~/')) {
    command = path.join(os.homedir(), command.slice(1));
  }
  const hasDirectory = command.includes('/') || command.includes(path.sep);
  if (hasDirectory && !path.isAbsolute(command) && workspaceRoot) {
    command = path.resolve(workspaceRoot, command);
  }
  return { command, args: ['lsp'] };
}

module.exports = { DEFAULT_SERVER_PATH, serverCommand };
