-- Starts the synapse language server (`synapse lsp`, stdio) for `synapse` buffers in
-- Neovim 0.7 and later, one client per project root, without nvim-lspconfig:
--
--   require('synapse.lsp').setup()                             -- `synapse` on PATH
--   require('synapse.lsp').setup({ cmd = { '/path/to/synapse', 'lsp' } })
--
-- Uses only what 0.7 has (vim.lsp.start_client, buf_attach_client); 0.8+ users may
-- prefer vim.lsp.start, which does the same bookkeeping.

local M = {}

local defaults = {
  cmd = { 'synapse', 'lsp' },
  -- The nearest directory above the file holding one of these is its project.
  root_markers = { '.git', 'Cargo.toml' },
}

-- client id per root directory, so every buffer of a project shares one server
local clients = {}

local function find_root(path, markers)
  local dir = vim.fn.fnamemodify(path, ':p:h')
  while true do
    for _, marker in ipairs(markers) do
      if vim.fn.isdirectory(dir .. '/' .. marker) == 1 or vim.fn.filereadable(dir .. '/' .. marker) == 1 then
        return dir
      end
    end
    local parent = vim.fn.fnamemodify(dir, ':h')
    if parent == dir then
      return nil
    end
    dir = parent
  end
end

function M.attach(bufnr, opts)
  local name = vim.api.nvim_buf_get_name(bufnr)
  local root = (name ~= '' and find_root(name, opts.root_markers)) or vim.fn.getcwd()
  local id = clients[root]
  if id == nil or vim.lsp.client_is_stopped(id) then
    id = vim.lsp.start_client({
      name = 'synapse',
      cmd = opts.cmd,
      root_dir = root,
      on_attach = opts.on_attach,
      capabilities = opts.capabilities,
    })
    clients[root] = id
  end
  if id then
    vim.lsp.buf_attach_client(bufnr, id)
  end
  return id
end

function M.setup(user_opts)
  local opts = vim.tbl_extend('force', defaults, user_opts or {})
  local group = vim.api.nvim_create_augroup('synapse_lsp', { clear = true })
  vim.api.nvim_create_autocmd('FileType', {
    group = group,
    pattern = 'synapse',
    callback = function(args)
      M.attach(args.buf, opts)
    end,
  })
end

return M
