;;; ivpc.el --- MOOS-IvP mission files with the ivpc language server (eglot)  -*- lexical-binding: t; -*-

;; Load it from your init file: (load "/path/to/ivpc/editors/emacs/ivpc.el")
;; Needs `ivpc' on PATH (pip install 'ivpc[lsp]') and eglot (built into Emacs 29; on Emacs 28
;; `M-x package-install RET eglot' or Debian's elpa-eglot).  See docs/editors.md.

(require 'eglot)

(define-derived-mode moos-mode prog-mode "MOOS"
  "Major mode for MOOS-IvP .moos and .bhv files (nsplug templates and plug files included)."
  (setq-local comment-start "// ")
  (setq-local comment-start-skip "//+\\s-*")
  (modify-syntax-entry ?/ ". 12" moos-mode-syntax-table)
  (modify-syntax-entry ?\n ">" moos-mode-syntax-table)
  (modify-syntax-entry ?_ "w" moos-mode-syntax-table))

(add-to-list 'auto-mode-alist '("\\.\\(moos\\|xmoos\\|bhv\\|xbhv\\)\\'" . moos-mode))
(add-to-list 'eglot-server-programs '(moos-mode . ("ivpc" "lsp")))
(add-hook 'moos-mode-hook #'eglot-ensure)

(provide 'ivpc)
;;; ivpc.el ends here
