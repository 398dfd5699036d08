-- Run by run.sh inside `nvim --headless`: attaches the language server the way
-- README.md tells Neovim users to (require('synapse.lsp').setup), with a stand-in
-- server, and checks that the client starts for a .syn buffer, receives the
-- server's diagnostics, and is shared by a second buffer of the same project.
-- Writes failures and a `counts PASSED FAILED` line to $SYNAPSE_VIM_TEST_LOG.

local here = vim.fn.fnamemodify(debug.getinfo(1, 'S').source:sub(2), ':p:h')
local harness = dofile(here .. '/harness.lua')
local check, finish = harness.check, harness.finish

local function synapse_clients(bufnr)
  local found = {}
  for _, client in pairs(vim.lsp.buf_get_clients(bufnr)) do
    if client.name == 'synapse' then
      table.insert(found, client)
    end
  end
  return found
end

local function open_and_wait(path)
  vim.cmd('edit ' .. vim.fn.fnameescape(path))
  local bufnr = vim.api.nvim_get_current_buf()
  local arrived = vim.wait(10000, function()
    return #vim.diagnostic.get(bufnr) > 0
  end, 20)
  return bufnr, arrived
end

local ok, err = pcall(function()
  require('synapse.lsp').setup({ cmd = { 'python3', here .. '/fake_lsp_server.py' } })

  local first, arrived = open_and_wait(here .. '/sample.syn')
  check(vim.bo[first].filetype == 'synapse', 'sample.syn has filetype synapse')
  check(arrived, 'diagnostics from the server arrived for sample.syn')
  local clients = synapse_clients(first)
  check(#clients == 1, 'one synapse client attached to sample.syn, got ' .. #clients)
  local diagnostic = vim.diagnostic.get(first)[1]
  if diagnostic then
    check(diagnostic.message == 'fake diagnostic from the test server', 'diagnostic message: ' .. diagnostic.message)
    local code = diagnostic.code or (diagnostic.user_data and diagnostic.user_data.lsp and diagnostic.user_data.lsp.code)
    check(code == 'E0000', 'diagnostic code E0000, got ' .. tostring(code))
  end

  local second, arrived_second = open_and_wait(here .. '/indent.syn')
  check(arrived_second, 'diagnostics from the server arrived for indent.syn')
  local second_clients = synapse_clients(second)
  check(
    #second_clients == 1 and clients[1] ~= nil and second_clients[1].id == clients[1].id,
    'indent.syn shares the client of its project'
  )
  check(#vim.lsp.get_active_clients() == 1, 'one server runs for the project')
end)
check(ok, 'no Lua error: ' .. tostring(err))
finish()
