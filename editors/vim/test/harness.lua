-- Shared by the headless Neovim checks (check_lsp.lua, check_real_lsp.lua): `check`
-- records a result, `finish` writes failures and a `counts PASSED FAILED` line to
-- $SYNAPSE_VIM_TEST_LOG, stops the language clients and quits (non-zero on failure).

local M = {}
local lines, passed = {}, 0

function M.check(ok, what)
  if ok then
    passed = passed + 1
  else
    table.insert(lines, 'FAIL ' .. what)
  end
end

function M.finish()
  local failed = #lines
  table.insert(lines, string.format('counts %d %d', passed, failed))
  vim.fn.writefile(lines, os.getenv('SYNAPSE_VIM_TEST_LOG'))
  for _, client in pairs(vim.lsp.get_active_clients()) do
    client.stop()
  end
  vim.wait(2000, function()
    return #vim.lsp.get_active_clients() == 0
  end, 20)
  vim.cmd(failed > 0 and 'cquit 1' or 'qall!')
end

return M
