-- The mmapf-ql language server for Neovim 0.11+: put this folder on 'runtimepath' and
-- `vim.lsp.enable('mmapf_ql')` (plugin/mmapf_ql.lua does that unless g:mmapf_ql_autostart = false).
-- Set g:mmapf_ql_cmd to start another executable, e.g. { '/path/.venv/bin/mmapf-ql', 'serve' }.
return {
  cmd = vim.g.mmapf_ql_cmd or { 'mmapf-ql', 'serve' },
  filetypes = { 'mmapf-ql' },
  root_markers = { 'pyproject.toml', '.git' },
}
