" synapse preference programs. `set`, not `setfiletype`: a .syn file is synapse even
" if an earlier rule guessed otherwise.
autocmd BufRead,BufNewFile *.syn set filetype=synapse
