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

--- Draws the answer to the question under the cursor (with `bang`: the current plan) through the
--- server's mmapf-ql.showPlan command, keeps the paths in b:mmapf_ql_picture ({ title, svg, html })
--- and opens the SVG with vim.ui.open where Neovim has it (0.10+); otherwise it says where it is.
function M.show_plan(bang)
  local bufnr = vim.api.nvim_get_current_buf()
  local line = bang and vim.NIL or (vim.api.nvim_win_get_cursor(0)[1] - 1)
  local params = { command = 'mmapf-ql.showPlan', arguments = { { uri = vim.uri_from_bufnr(bufnr), line = line } } }
  vim.lsp.buf_request(bufnr, 'workspace/executeCommand', params, function(err, result)
    if err or not result then
      vim.notify('mmapf-ql: ' .. (err and err.message or 'no picture'), vim.log.levels.ERROR)
      return
    end
    vim.b[bufnr].mmapf_ql_picture = result
    if vim.ui.open then
      vim.ui.open(result.svg)
    end
    vim.notify(result.title .. ': ' .. result.svg .. (result.html ~= vim.NIL and (' (animated: ' .. result.html .. ')') or ''))
  end)
end

return M
