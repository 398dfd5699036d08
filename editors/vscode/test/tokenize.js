// Loads the Synapse TextMate grammar the way VS Code does (vscode-textmate over the
// Oniguruma regex engine compiled to WebAssembly) and tokenizes text with it, so the
// tests see exactly the scopes an editor would.

'use strict';

const fs = require('node:fs');
const path = require('node:path');
const vsctm = require('vscode-textmate');
const oniguruma = require('vscode-oniguruma');

const GRAMMAR_PATH = path.join(__dirname, '..', 'syntaxes', 'synapse.tmLanguage.json');
const SCOPE_NAME = 'source.synapse';

let grammarPromise;

/** The grammar, loaded once per test process. */
function loadGrammar() {
  if (!grammarPromise) {
    const wasm = fs.readFileSync(require.resolve('vscode-oniguruma/release/onig.wasm'));
    const onigLib = oniguruma.loadWASM(wasm.buffer).then(() => ({
      createOnigScanner: (sources) => new oniguruma.OnigScanner(sources),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }));
    const registry = new vsctm.Registry({
      onigLib,
      loadGrammar: async (scopeName) => {
        if (scopeName !== SCOPE_NAME) return null;
        const text = fs.readFileSync(GRAMMAR_PATH, 'utf8');
        return vsctm.parseRawGrammar(text, GRAMMAR_PATH);
      },
    });
    grammarPromise = registry.loadGrammar(SCOPE_NAME).then((grammar) => {
      if (!grammar) throw new Error(`grammar ${SCOPE_NAME} did not load from ${GRAMMAR_PATH}`);
      return grammar;
    });
  }
  return grammarPromise;
}

/**
 * Tokenizes a whole document, carrying the rule stack from line to line as an editor
 * does. Returns one array per line of `{ text, start, end, scopes }`.
 */
async function tokenizeDocument(source) {
  const grammar = await loadGrammar();
  let state = vsctm.INITIAL;
  return source.split('\n').map((line) => {
    const result = grammar.tokenizeLine(line, state);
    state = result.ruleStack;
    return result.tokens.map((t) => ({
      text: line.slice(t.startIndex, t.endIndex),
      start: t.startIndex,
      end: t.endIndex,
      scopes: t.scopes,
    }));
  });
}

/**
 * The token that starts where the `nth` occurrence of `needle` starts on `line`, and
 * the text it covers. Throws when `needle` is not on the line or no token starts there
 * (the grammar then merged it with what precedes it, which is a finding in itself).
 */
function tokenAt(lineText, lineTokens, needle, nth = 0) {
  let index = -1;
  for (let i = 0; i <= nth; i++) {
    index = lineText.indexOf(needle, index + 1);
    if (index < 0) throw new Error(`${JSON.stringify(needle)} #${nth} not found in ${JSON.stringify(lineText)}`);
  }
  const token = lineTokens.find((t) => t.start === index);
  if (!token) {
    const covering = lineTokens.find((t) => t.start < index && index < t.end);
    throw new Error(
      `no token starts at ${JSON.stringify(needle)} in ${JSON.stringify(lineText)}; ` +
        `it is inside ${JSON.stringify(covering && covering.text)} (${covering && covering.scopes.join(' ')})`,
    );
  }
  return token;
}

module.exports = { loadGrammar, tokenizeDocument, tokenAt };
