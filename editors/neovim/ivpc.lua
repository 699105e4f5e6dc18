-- ivpc language server for Neovim 0.11+ (vim.lsp.config). Put this file in your config, e.g.
-- ~/.config/nvim/plugin/ivpc.lua, or copy its lines into init.lua. Needs `ivpc` on PATH
-- (pip install 'ivpc[lsp]'); set `cmd` to a full path otherwise. See docs/editors.md.
vim.filetype.add({
  extension = { moos = "moos", xmoos = "moos", bhv = "bhv", xbhv = "bhv" },
})

vim.lsp.config("ivpc", {
  cmd = { "ivpc", "lsp" },
  -- TOML: fleet files (the server answers only those and ivpc.toml).
  filetypes = { "moos", "bhv", "toml" },
  root_markers = { "ivpc.toml", "fleet.toml", ".git" },
})
vim.lsp.enable("ivpc")
