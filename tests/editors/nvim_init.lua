-- Headless Neovim test (tests/test_editors.py): load editors/nvim as a plugin, open the script
-- given on the command line, wait for the real server's diagnostics, hover a question, and write
-- what came back as JSON to $MMAPF_QL_RESULT.
vim.opt.runtimepath:prepend(os.getenv('MMAPF_QL_NVIM'))
vim.g.mmapf_ql_cmd = vim.fn.json_decode(os.getenv('MMAPF_QL_CMD'))

local function finish(result)
  local file = io.open(os.getenv('MMAPF_QL_RESULT'), 'w')
  file:write(vim.fn.json_encode(result))
  file:close()
  vim.cmd('qall!')
end

vim.api.nvim_create_autocmd('VimEnter', {
  callback = function()
    local buf = vim.api.nvim_get_current_buf()
    local clients = vim.lsp.get_clients or vim.lsp.get_active_clients
    local result = { filetype = vim.bo[buf].filetype, version = tostring(vim.version().minor) }
    result.attached = vim.wait(30000, function() return #clients({ bufnr = buf }) > 0 end, 50)
    vim.wait(60000, function() return #vim.diagnostic.get(buf) > 0 end, 50)
    result.diagnostics = {}
    for _, d in ipairs(vim.diagnostic.get(buf)) do
      table.insert(result.diagnostics, { line = d.lnum, message = d.message })
    end
    local params = { textDocument = { uri = vim.uri_from_bufnr(buf) }, position = { line = 3, character = 5 } }
    local responses = vim.lsp.buf_request_sync(buf, 'textDocument/hover', params, 60000) or {}
    for _, response in pairs(responses) do
      if response.result then
        result.hover = response.result.contents.value
      elseif response.err then
        result.hover_error = response.err.message
      end
    end
    finish(result)
  end,
})
