-- Run by tests/lsp/test_lsp_editors.py inside a headless Neovim that loaded one of the configs of
-- editors/neovim: waits for the ivpc client to attach and publish diagnostics, asks for a hover,
-- prints what it got (one fact a line) and quits.
local out = io.stdout
local function say(text) out:write(text .. "\n") out:flush() end
local get_clients = vim.lsp.get_clients or vim.lsp.get_active_clients
local timeout = tonumber(os.getenv("IVPC_PROBE_TIMEOUT_MS") or "60000")

local attached = vim.wait(timeout, function() return #get_clients({ bufnr = 0 }) > 0 end, 50)
if not attached then say("no client") vim.cmd("cquit 1") end
say("attached " .. get_clients({ bufnr = 0 })[1].name)

vim.wait(timeout, function() return #vim.diagnostic.get(0) > 0 end, 50)
for _, d in ipairs(vim.diagnostic.get(0)) do
  say(string.format("diagnostic %s %d", tostring(d.code or (d.user_data and d.user_data.lsp and d.user_data.lsp.code)), d.lnum))
end

local params = {
  textDocument = { uri = vim.uri_from_bufnr(0) },
  position = { line = tonumber(os.getenv("IVPC_PROBE_LINE")), character = tonumber(os.getenv("IVPC_PROBE_CHAR")) },
}
local answers = vim.lsp.buf_request_sync(0, "textDocument/hover", params, timeout) or {}
for _, answer in pairs(answers) do
  if answer.result and answer.result.contents then
    local value = answer.result.contents.value or ""
    say("hover " .. (vim.split(value, "\n")[1] or ""))
  end
end
vim.cmd("qall!")
