// Scope assertions for the Synapse TextMate grammar, run with `npm test`
// (node's built-in test runner). Each case names a token on a sample line and the
// innermost scope it must get; a case whose token is merged into a neighbour, or gets
// a different scope, fails with the token's actual text and full scope stack.

'use strict';

const { test } = require('node:test');
const assert = require('node:assert/strict');
const { tokenizeDocument, tokenAt } = require('./tokenize');

/**
 * Asserts the scopes of chosen tokens in `source` (one or more lines, tokenized as a
 * document so multi-line constructs carry their state).
 *
 * A case is `[lineIndex, needle, scope, options]`: the token starting at the `nth`
 * occurrence of `needle` on that line must have `scope` innermost, and must cover
 * exactly `text` (defaults to `needle`; `text: null` skips that check, for tokens
 * inside comments and strings).
 */
async function expectScopes(source, cases) {
  const lines = source.split('\n');
  const tokens = await tokenizeDocument(source);
  for (const [lineIndex, needle, scope, options = {}] of cases) {
    const { nth = 0 } = options;
    const text = options.text === undefined ? needle : options.text;
    const token = tokenAt(lines[lineIndex], tokens[lineIndex], needle, nth);
    const where = `${JSON.stringify(needle)} #${nth} on ${JSON.stringify(lines[lineIndex])}`;
    const innermost = token.scopes[token.scopes.length - 1];
    assert.equal(innermost, scope, `${where}: scopes are ${token.scopes.join(' ')}`);
    if (text !== null) {
      assert.equal(token.text, text, `${where}: token covers ${JSON.stringify(token.text)}`);
    }
  }
}

test('every token lives under source.synapse', async () => {
  const tokens = await tokenizeDocument('concept c() -> bool = true');
  for (const t of tokens[0]) assert.equal(t.scopes[0], 'source.synapse');
});

test('module doc, doc and plain comments are told apart', async () => {
  await expectScopes(
    [
      '//! When is a location a good place to pull over?',
      '/// True where the nearest `o` is farther away than `alpha`.',
      '// an ordinary remark',
      '//// a banner is not a doc comment',
      'concept c() -> bool = true // trailing',
    ].join('\n'),
    [
      [0, '//!', 'punctuation.definition.comment.synapse'],
      [0, ' When', 'comment.line.documentation.module.synapse', { text: null }],
      [1, '///', 'punctuation.definition.comment.synapse'],
      [1, ' True', 'comment.line.documentation.synapse', { text: null }],
      [1, '`o`', 'markup.inline.raw.synapse'],
      [2, ' an', 'comment.line.double-slash.synapse', { text: null }],
      [3, '////', 'punctuation.definition.comment.synapse', { text: '//' }],
      [3, '// a banner', 'comment.line.double-slash.synapse', { text: null, nth: 0 }],
      [4, ' trailing', 'comment.line.double-slash.synapse', { text: null }],
      [4, 'true', 'constant.language.boolean.synapse'],
    ],
  );
});

test('imports name a module or a path', async () => {
  await expectScopes('import prelude\nimport "lib/extra.syn"', [
    [0, 'import', 'keyword.control.import.synapse'],
    [0, 'prelude', 'entity.name.namespace.synapse'],
    [1, 'import', 'keyword.control.import.synapse'],
    [1, '"', 'punctuation.definition.string.begin.synapse'],
    [1, 'lib/extra.syn', 'string.quoted.double.synapse'],
  ]);
});

test('domain lists declare classes, across lines', async () => {
  await expectScopes(
    [
      'domain {',
      '    objects  barricade, board,',
      '             person // people too',
      '    terrains sidewalk, grass',
      '}',
      'concept c() -> bool = true',
    ].join('\n'),
    [
      [0, 'domain', 'keyword.control.definition.domain.synapse'],
      [1, 'objects', 'keyword.control.definition.objects.synapse'],
      [1, 'barricade', 'entity.name.constant.class.synapse'],
      [1, ',', 'punctuation.separator.comma.synapse'],
      [2, 'person', 'entity.name.constant.class.synapse'],
      [2, ' people', 'comment.line.double-slash.synapse', { text: null }],
      [3, 'terrains', 'keyword.control.definition.terrains.synapse'],
      [3, 'grass', 'entity.name.constant.class.synapse'],
      [4, '}', 'punctuation.section.braces.end.synapse'],
      // The list ended at `}`: what follows is ordinary code again.
      [5, 'concept', 'keyword.control.definition.concept.synapse'],
      [5, 'c(', 'entity.name.function.concept.synapse', { text: 'c' }],
    ],
  );
});

test('concept definitions: name, parameters, types, body', async () => {
  const line = 'concept is_far_away_from(o: object, alpha: meters) -> bool = distance_to(o) > alpha';
  await expectScopes(line, [
    [0, 'concept', 'keyword.control.definition.concept.synapse'],
    [0, 'is_far_away_from', 'entity.name.function.concept.synapse'],
    [0, 'o:', 'variable.parameter.synapse', { text: 'o' }],
    [0, ':', 'punctuation.separator.colon.synapse'],
    [0, 'object', 'storage.type.primitive.synapse'],
    [0, 'alpha', 'variable.parameter.synapse'],
    [0, 'meters', 'storage.type.primitive.synapse'],
    [0, '->', 'keyword.operator.arrow.synapse'],
    [0, 'bool', 'storage.type.primitive.synapse'],
    [0, '= ', 'keyword.operator.assignment.synapse', { text: '=' }],
    [0, 'distance_to', 'support.function.builtin.synapse'],
    [0, '> alpha', 'keyword.operator.comparison.synapse', { text: '>' }],
    [0, 'alpha', 'variable.other.synapse', { nth: 1 }],
  ]);
});

test('parameter lists may span lines', async () => {
  await expectScopes('concept between(lo: meters,\n                hi: meters) -> bool = true', [
    [0, 'lo', 'variable.parameter.synapse'],
    [1, 'hi', 'variable.parameter.synapse'],
    [1, 'meters', 'storage.type.primitive.synapse'],
    [1, ')', 'punctuation.section.parens.end.synapse'],
    [1, 'bool', 'storage.type.primitive.synapse'],
  ]);
});

test('builtins: a definition name is not a call; `terrain` is a type or a feature by position', async () => {
  await expectScopes(
    [
      'builtin distance_to(c: object | terrain) -> meters',
      'builtin terrain() -> terrain',
      'concept is_on(t: terrain) -> bool = terrain == t',
    ].join('\n'),
    [
      [0, 'builtin', 'keyword.control.definition.builtin.synapse'],
      [0, 'distance_to', 'entity.name.function.builtin.synapse'],
      [0, '|', 'keyword.operator.union.synapse'],
      [0, 'terrain', 'storage.type.primitive.synapse'],
      [1, 'terrain', 'entity.name.function.builtin.synapse'],
      [1, 'terrain', 'storage.type.primitive.synapse', { nth: 1 }],
      [2, 'is_on', 'entity.name.function.concept.synapse'],
      [2, 'terrain', 'storage.type.primitive.synapse'],
      [2, 'terrain', 'support.function.builtin.synapse', { nth: 1 }],
      [2, '==', 'keyword.operator.comparison.synapse'],
    ],
  );
});

test('preferences: name, label set, rule labels, conditions, holes', async () => {
  await expectScopes(
    [
      'preference is_safe -> {safe, unsafe} {',
      '    safe   when is_on(sidewalk) and is_far_away_from(person, ?d_person in 0..30)',
      '                and not is_in_the_way() or not is_inclined(?max_slope)',
      '    safe   when is_on(tiles) and not is_in_front_of(entrance, ?)',
      '    unsafe otherwise',
      '}',
    ].join('\n'),
    [
      [0, 'preference', 'keyword.control.definition.preference.synapse'],
      [0, 'is_safe', 'entity.name.function.preference.synapse'],
      [0, '->', 'keyword.operator.arrow.synapse'],
      [0, '{', 'punctuation.section.braces.begin.synapse'],
      [0, 'safe', 'entity.name.label.synapse', { nth: 1 }],
      [0, 'unsafe', 'entity.name.label.synapse'],
      [0, '{', 'punctuation.section.braces.begin.synapse', { nth: 1 }],
      [1, 'safe', 'constant.other.label.synapse'],
      [1, 'when', 'keyword.control.conditional.synapse'],
      [1, 'is_on', 'variable.function.synapse'],
      [1, 'sidewalk', 'variable.other.synapse'],
      [1, 'and', 'keyword.operator.logical.synapse'],
      [1, '?d_person', 'variable.other.hole.synapse'],
      [1, 'in 0', 'keyword.operator.in.synapse', { text: 'in' }],
      [1, '0..', 'constant.numeric.decimal.synapse', { text: '0' }],
      [1, '..', 'keyword.operator.range.synapse'],
      [1, '30', 'constant.numeric.decimal.synapse'],
      [2, 'not', 'keyword.operator.logical.synapse'],
      [2, 'or', 'keyword.operator.logical.synapse'],
      [2, 'is_in_the_way', 'variable.function.synapse'],
      [2, '?max_slope', 'variable.other.hole.synapse'],
      [3, '?', 'variable.other.hole.anonymous.synapse'],
      [3, ')', 'punctuation.section.parens.end.synapse', { nth: 1 }],
      [4, 'unsafe', 'constant.other.label.synapse'],
      [4, 'otherwise', 'keyword.control.conditional.synapse'],
    ],
  );
});

test('learned blocks: strings, holes, numbers with units, intervals', async () => {
  await expectScopes(
    [
      'learned from "demos/contingency.toml" {',
      '    ?d_person  = 2.152957 m  optimal 1.98 .. 2.31',
      '    ?max_slope = 2.5 deg     optimal 2.1 .. inf',
      '    ?_1        = 150 cm      optimal 140cm .. 160 cm',
      '}',
    ].join('\n'),
    [
      [0, 'learned', 'keyword.control.learned.synapse'],
      [0, 'from', 'keyword.control.learned.synapse'],
      [0, 'demos/contingency.toml', 'string.quoted.double.synapse'],
      [0, '" {', 'punctuation.definition.string.end.synapse', { text: '"' }],
      [1, '?d_person', 'variable.other.hole.synapse'],
      [1, '=', 'keyword.operator.assignment.synapse'],
      [1, '2.152957', 'constant.numeric.decimal.synapse'],
      [1, 'm ', 'keyword.other.unit.m.synapse', { text: 'm' }],
      [1, 'optimal', 'keyword.control.learned.synapse'],
      [1, '1.98', 'constant.numeric.decimal.synapse'],
      [2, '2.5', 'constant.numeric.decimal.synapse'],
      [2, 'deg', 'keyword.other.unit.deg.synapse'],
      [2, 'inf', 'constant.numeric.infinity.synapse'],
      [3, '?_1', 'variable.other.hole.synapse'],
      [3, 'cm', 'keyword.other.unit.cm.synapse'],
      [3, '140', 'constant.numeric.decimal.synapse'],
      [3, 'cm', 'keyword.other.unit.cm.synapse', { nth: 1 }],
    ],
  );
});

test('`==` compares and `=` binds; minus is a sign only where no operand precedes it', async () => {
  await expectScopes(
    [
      'concept flat() -> bool = slope() == 0 deg and depth() != -0.3',
      'concept f(m: meters) -> meters = if m >= 10 m then -1.5 m else m - 2',
      'concept g(x: num) -> num = x-1',
    ].join('\n'),
    [
      [0, '=', 'keyword.operator.assignment.synapse'],
      [0, '==', 'keyword.operator.comparison.synapse'],
      [0, '!=', 'keyword.operator.comparison.synapse'],
      [0, 'slope', 'support.function.builtin.synapse'],
      [0, '0', 'constant.numeric.decimal.synapse'],
      [0, '-0.3', 'constant.numeric.decimal.synapse'],
      [1, 'm:', 'variable.parameter.synapse', { text: 'm' }],
      [1, 'if', 'keyword.control.conditional.synapse'],
      [1, 'm >=', 'variable.other.synapse', { text: 'm' }],
      [1, '>=', 'keyword.operator.comparison.synapse'],
      [1, 'm then', 'keyword.other.unit.m.synapse', { text: 'm' }],
      [1, 'then', 'keyword.control.conditional.synapse'],
      [1, '-1.5', 'constant.numeric.decimal.synapse'],
      [1, 'else', 'keyword.control.conditional.synapse'],
      [1, 'm -', 'variable.other.synapse', { text: 'm' }],
      [1, '- 2', 'keyword.operator.arithmetic.synapse', { text: '-' }],
      [2, '-1', 'keyword.operator.arithmetic.synapse', { text: '-' }],
      [2, '1', 'constant.numeric.decimal.synapse', { nth: 0 }],
    ],
  );
});

test('an unterminated string stops at the end of its line', async () => {
  await expectScopes('learned from "demos.toml\nconcept after() -> bool = false', [
    [0, 'demos.toml', 'string.quoted.double.synapse'],
    [1, 'concept', 'keyword.control.definition.concept.synapse'],
    [1, 'after', 'entity.name.function.concept.synapse'],
    [1, 'false', 'constant.language.boolean.synapse'],
  ]);
});

test('a half-typed domain block does not swallow the definitions after it', async () => {
  await expectScopes('domain {\n    objects car, pole\nconcept near() -> bool = true', [
    [1, 'pole', 'entity.name.constant.class.synapse'],
    [2, 'concept', 'keyword.control.definition.concept.synapse'],
    [2, 'near', 'entity.name.function.concept.synapse'],
  ]);
});

test('slips from other languages are marked invalid', async () => {
  await expectScopes('concept c() -> bool = a && b || !c;', [
    [0, '&&', 'invalid.illegal.operator.synapse'],
    [0, '||', 'invalid.illegal.operator.synapse'],
    [0, '!', 'invalid.illegal.operator.synapse'],
    [0, ';', 'invalid.illegal.operator.synapse'],
  ]);
});

test('every non-blank token of the example program gets a scope of its own', async () => {
  const fs = require('node:fs');
  const path = require('node:path');
  const source = fs.readFileSync(path.join(__dirname, 'fixtures', 'example.syn'), 'utf8');
  const lines = await tokenizeDocument(source);
  const unscoped = [];
  lines.forEach((tokens, lineIndex) => {
    for (const t of tokens) {
      if (t.text.trim() !== '' && t.scopes.length < 2) unscoped.push(`${lineIndex + 1}: ${JSON.stringify(t.text)}`);
      if (t.scopes.some((s) => s.startsWith('invalid.'))) unscoped.push(`${lineIndex + 1}: ${JSON.stringify(t.text)} is invalid`);
    }
  });
  assert.deepEqual(unscoped, []);
});

test('a half-typed parameter list does not swallow the definitions after it', async () => {
  await expectScopes('concept between(lo: meters,\nconcept after() -> bool = false\nbuiltin f(x: num = 1', [
    [0, 'lo', 'variable.parameter.synapse'],
    [1, 'concept', 'keyword.control.definition.concept.synapse'],
    [1, 'after', 'entity.name.function.concept.synapse'],
    [1, 'bool', 'storage.type.primitive.synapse'],
    [2, '=', 'keyword.operator.assignment.synapse'],
    [2, '1', 'constant.numeric.decimal.synapse'],
  ]);
});
