vim.bo.commentstring = '# %s'
vim.bo.comments = ':#'
-- :MmapfShowPlan draws the answer to the question under the cursor; :MmapfShowPlan! the current plan.
vim.api.nvim_buf_create_user_command(0, 'MmapfShowPlan', function(opts) require('mmapf_ql').show_plan(opts.bang) end,
  { bang = true, desc = 'mmapf-ql: the picture of the answer under the cursor (! for the current plan)' })
