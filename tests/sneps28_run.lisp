;;;; Run one SNePSLOG file in SNePS 2.8 as its `demo` command does, each statement echoed
;;;; before SNePS's reply, then leave:  sbcl --core SNEPS-CORE --script sneps28_run.lisp FILE
;;;; An error SNePSLOG can continue from is printed on one line and continued, as a user
;;;; at the demo would choose "Continue with SNePSLOG".
(setf sb-ext:*evaluator-mode* :interpret)  ; SNePSLOG evaluates forms: compiling each is slow
(let* ((file (second sb-ext:*posix-argv*))
       (in (make-concatenated-stream
            (make-echo-stream (open file :external-format :latin-1) *standard-output*)
            (make-string-input-stream (format nil "~%lisp~%")))))
  (handler-bind ((warning #'muffle-warning)
                 (error (lambda (c)
                          (format t "~&snarpy: SNePS error: ~A~%" c)
                          (let ((r (find-restart 'continue c)))
                            (if r (invoke-restart r) (sb-ext:exit :code 3 :abort t))))))
    (sneps:snepslog :inunit in :hello-text nil :bye-text "snarpy: end")))
(finish-output)
(sb-ext:exit :code 0 :abort t)
