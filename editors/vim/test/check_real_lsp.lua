-- Run by run.sh inside `nvim --headless` when a synapse binary is available
-- ($SYNAPSE_BIN): attaches the real `synapse lsp` the way README.md says, opens a
-- program with an error, and checks the coded diagnostic, a hover and a definition
-- into the prelude as Neovim's own LSP client receives them.
-- Writes failures and a `counts PASSED FAILED` line to $SYNAPSE_VIM_TEST_LOG.

local here = vim.fn.fnamemodify(debug.getinfo(1, 'S').source:sub(2), ':p:h')
local harness = dofile(here .. '/harness.lua')
local check, finish = harness.check, harness.finish

-- One request, answered by the single attached client.
local function request(bufnr, method, params)
  local answers = vim.lsp.buf_request_sync(bufnr, method, params, 10000) or {}
  for _, answer in pairs(answers) do
    return answer.result, answer.err
  end
end

local ok, err = pcall(function()
  require('synapse.lsp').setup({ cmd = { os.getenv('SYNAPSE_BIN'), 'lsp' } })

  local dir = vim.fn.tempname()
  vim.fn.mkdir(dir, 'p')
  local path = dir .. '/typo.syn'
  vim.fn.writefile({
    'domain { objects person terrains sidewalk }',
    'preference p -> {safe, unsafe} {',
    '    safe   when is_on(sidewalk) and is_far_away_from(persn, ?d)',
    '    unsafe otherwise',
    '}',
  }, path)
  vim.cmd('edit ' .. vim.fn.fnameescape(path))
  local bufnr = vim.api.nvim_get_current_buf()
  local arrived = vim.wait(10000, function()
    return #vim.diagnostic.get(bufnr) > 0
  end, 20)
  check(arrived, 'diagnostics from synapse lsp arrived')
  local d = vim.diagnostic.get(bufnr)[1]
  if d then
    local code = d.code or (d.user_data and d.user_data.lsp and d.user_data.lsp.code)
    check(code == 'E0202', 'diagnostic code E0202, got ' .. tostring(code))
    check(d.lnum == 2 and d.col == 53, string.format('diagnostic at 2:53, got %d:%d', d.lnum, d.col))
    check(d.message:find('[unknown-class]', 1, true) ~= nil, 'message names the code: ' .. d.message)
  end

  local at = { textDocument = vim.lsp.util.make_text_document_params(bufnr) }
  at.position = { line = 2, character = 38 } -- on is_far_away_from
  local hover = request(bufnr, 'textDocument/hover', at)
  local text = hover and hover.contents and hover.contents.value or ''
  check(text:find('concept is_far_away_from(o: object, alpha: meters) -> bool', 1, true) ~= nil,
    'hover shows the signature, got ' .. text)

  at.position = { line = 2, character = 20 } -- on is_on
  local location = request(bufnr, 'textDocument/definition', at)
  local uri = location and (location.uri or (location[1] and location[1].uri)) or ''
  check(uri:find('/synapse%-stdlib/prelude%.syn$') ~= nil, 'definition in the prelude, got ' .. uri)
end)
check(ok, 'no Lua error: ' .. tostring(err))
finish()
