;;; emacs_probe.el --- run by tests/lsp/test_lsp_editors.py in `emacs --batch'  -*- lexical-binding: t; -*-
;; After editors/emacs/ivpc.el: visit the file named by IVPC_PROBE_FILE, let eglot connect as
;; `eglot-ensure' does, wait for the diagnostics, ask for a hover, print one fact a line, exit.

(defun ivpc-probe--say (fmt &rest args)
  (princ (concat (apply #'format fmt args) "\n")))

(defun ivpc-probe--code (diagnostic)
  "The LSP code of a flymake DIAGNOSTIC made by eglot (kept in its data), else ?."
  (let* ((data (flymake-diagnostic-data diagnostic))
         (lsp (or (alist-get 'eglot-lsp-diag data) (cdr-safe data))))
    (format "%s" (or (and (listp lsp) (plist-get lsp :code)) "?"))))

(let* ((file (getenv "IVPC_PROBE_FILE"))
       (line (string-to-number (getenv "IVPC_PROBE_LINE")))
       (char (string-to-number (getenv "IVPC_PROBE_CHAR")))
       (deadline (+ (float-time) 60))
       (diagnostics nil))
  (find-file file)
  ;; eglot-ensure connects from post-command-hook, which batch mode never runs by itself.
  (run-hooks 'post-command-hook)
  (while (and (not (eglot-current-server)) (< (float-time) deadline))
    (accept-process-output nil 0.05))
  (unless (eglot-current-server)
    (ivpc-probe--say "no server")
    (kill-emacs 1))
  (ivpc-probe--say "attached %s" (plist-get (eglot--server-info (eglot-current-server)) :name))
  (while (and (null diagnostics) (< (float-time) deadline))
    (accept-process-output nil 0.05)
    (flymake-start)
    (setq diagnostics (flymake-diagnostics)))
  (dolist (d diagnostics)
    (ivpc-probe--say "diagnostic %s %d"
                     (ivpc-probe--code d)
                     (1- (line-number-at-pos (flymake-diagnostic-beg d)))))
  (let ((hover (jsonrpc-request (eglot-current-server) :textDocument/hover
                                (list :textDocument (eglot--TextDocumentIdentifier)
                                      :position (list :line line :character char)))))
    (ivpc-probe--say "hover %s" (car (split-string (or (plist-get (plist-get hover :contents) :value) "") "\n"))))
  (kill-emacs 0))
