-- Headless Neovim test (tests/test_editors.py): load editors/nvim as a plugin, open the script
-- given on the command line, wait for the real server's diagnostics, hover a question, then use
-- what Neovim's client has for the other features: the outline, go to definition, the quick fix
-- of a diagnostic, formatting and :MmapfShowPlan; write what came back as JSON to $MMAPF_QL_RESULT.
vim.opt.runtimepath:prepend(os.getenv('MMAPF_QL_NVIM'))
vim.g.mmapf_ql_cmd = vim.fn.json_decode(os.getenv('MMAPF_QL_CMD'))

local function finish(result)
  local file = io.open(os.getenv('MMAPF_QL_RESULT'), 'w')
  file:write(vim.fn.json_encode(result))
  file:close()
  vim.cmd('qall!')
end

local function first_result(responses)
  for _, response in pairs(responses or {}) do
    if response.result then
      return response.result
    end
  end
end

local function names(symbols, out)
  for _, s in ipairs(symbols or {}) do
    table.insert(out, s.name)
    names(s.children, out)
  end
  return out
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
    local uri = vim.uri_from_bufnr(buf)
    local params = { textDocument = { uri = uri }, position = { line = 3, character = 5 } }
    local responses = vim.lsp.buf_request_sync(buf, 'textDocument/hover', params, 60000) or {}
    for _, response in pairs(responses) do
      if response.result then
        result.hover = response.result.contents.value
      elseif response.err then
        result.hover_error = response.err.message
      end
    end

    -- go to definition: agent 2 of line 3 is defined in the instance's TOML
    local location = first_result(vim.lsp.buf_request_sync(buf, 'textDocument/definition',
      { textDocument = { uri = uri }, position = { line = 3, character = 15 } }, 10000))
    if location then
      vim.lsp.util.jump_to_location(location[1] or location, 'utf-16')
      result.definition = { file = vim.fn.fnamemodify(vim.api.nvim_buf_get_name(0), ':t'),
                            line = vim.api.nvim_win_get_cursor(0)[1] - 1,
                            text = vim.api.nvim_get_current_line() }
      vim.api.nvim_set_current_buf(buf)
    end

    -- the quick fix the diagnostic on line 5 carries, with the diagnostics as Neovim keeps them
    local line_diagnostics = vim.lsp.diagnostic.get_line_diagnostics(buf, 5)
    local actions = first_result(vim.lsp.buf_request_sync(buf, 'textDocument/codeAction', {
      textDocument = { uri = uri },
      range = { start = { line = 5, character = 0 }, ['end'] = { line = 5, character = 0 } },
      context = { diagnostics = line_diagnostics, only = { 'quickfix' } } }, 10000)) or {}
    result.actions = {}
    for _, action in ipairs(actions) do
      table.insert(result.actions, action.title)
    end
    if actions[1] then
      vim.lsp.util.apply_workspace_edit(actions[1].edit, 'utf-16')
      vim.wait(500, function() return false end, 50)  -- let the change reach the server
    end

    -- formatting, as :lua vim.lsp.buf.format() (formatting_sync before 0.8)
    if vim.lsp.buf.format then
      vim.lsp.buf.format({ timeout_ms = 10000 })
    else
      vim.lsp.buf.formatting_sync(nil, 10000)
    end
    result.formatted = vim.api.nvim_buf_get_lines(buf, 0, -1, false)

    -- the outline after both edits (the server has the edited text: didChange is sent first)
    vim.wait(1000, function() return false end, 50)
    result.symbols = names(first_result(vim.lsp.buf_request_sync(buf, 'textDocument/documentSymbol',
      { textDocument = { uri = uri } }, 10000)), {})

    -- :MmapfShowPlan on the question of line 3 (1-based line 4)
    vim.api.nvim_win_set_cursor(0, { 4, 0 })
    vim.cmd('MmapfShowPlan')
    vim.wait(60000, function() return vim.b[buf].mmapf_ql_picture ~= nil end, 50)
    result.picture = vim.b[buf].mmapf_ql_picture
    result.picture_readable = result.picture and vim.fn.filereadable(result.picture.svg) == 1
    finish(result)
  end,
})
