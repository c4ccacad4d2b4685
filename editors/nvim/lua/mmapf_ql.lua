-- Starting mmapf-ql on Neovim older than 0.11, from the same settings as lsp/mmapf_ql.lua.
local M = {}

--- The server settings: lsp/mmapf_ql.lua, found on 'runtimepath'.
function M.config()
  local file = vim.api.nvim_get_runtime_file('lsp/mmapf_ql.lua', false)[1]
  return dofile(file)
end

--- Attaches buffer `bufnr` to the one mmapf-ql client, starting it on first use.
function M.attach(bufnr)
  if not M.client_id then
    local config = M.config()
    local file = vim.api.nvim_buf_get_name(bufnr)
    local root = vim.fs and vim.fs.find and vim.fs.find(config.root_markers, { upward = true, path = vim.fs.dirname(file) })[1]
    M.client_id = vim.lsp.start_client({
      name = 'mmapf_ql',
      cmd = config.cmd,
      root_dir = root and vim.fs.dirname(root) or vim.fn.getcwd(),
      on_exit = function() M.client_id = nil end,
    })
  end
  if M.client_id then
    vim.lsp.buf_attach_client(bufnr, M.client_id)
  end
end

return M
