-- Starts the mmapf-ql language server for mmapf-ql buffers (ftdetect/ maps *.mmq to them),
-- unless g:mmapf_ql_autostart is false.
if vim.g.mmapf_ql_autostart == false then
  return
end
if vim.lsp.enable then
  vim.lsp.enable('mmapf_ql')
else
  vim.api.nvim_create_autocmd('FileType', {
    pattern = 'mmapf-ql',
    callback = function(args) require('mmapf_ql').attach(args.buf) end,
  })
end
