-- ivpc language server for Neovim 0.7 to 0.10 (before vim.lsp.config): one client, started with
-- vim.lsp.start_client and attached to each mission buffer. See docs/editors.md.
vim.g.do_filetype_lua = 1 -- Neovim 0.7: vim.filetype.add needs the Lua filetype detection
vim.filetype.add({
  extension = { moos = "moos", xmoos = "moos", bhv = "bhv", xbhv = "bhv" },
})

local client_id = nil
vim.api.nvim_create_autocmd("FileType", {
  pattern = { "moos", "bhv", "toml" },
  callback = function(args)
    if client_id == nil then
      client_id = vim.lsp.start_client({ name = "ivpc", cmd = { "ivpc", "lsp" }, root_dir = vim.fn.getcwd() })
    end
    if client_id ~= nil then
      vim.lsp.buf_attach_client(args.buf, client_id)
    end
  end,
})
