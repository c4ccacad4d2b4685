" *.mmq files are mmapf-ql query scripts.
autocmd BufRead,BufNewFile *.mmq setfiletype mmapf-ql
