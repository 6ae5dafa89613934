;;;; How `snarpy run FILE.lisp` runs a higher brain in Common Lisp:
;;;;
;;;;   sbcl --script run.lisp FILE
;;;;
;;;; It loads FILE as `sbcl --script FILE` would (FILE's *load-truename* is FILE's own), but
;;;; a condition FILE leaves unhandled ends the brain with one line on stderr, naming FILE
;;;; and the condition (for a read error, where in FILE), and exit status 1: SBCL itself
;;;; would print a backtrace of some forty lines, whose last says only that it quit.

(defun one-line (text)
  "TEXT with every run of whitespace made one space: SBCL reports span lines."
  (with-output-to-string (out)
    (let ((space nil))
      (loop for char across (string-trim '(#\Space #\Newline #\Tab) text)
            do (cond ((member char '(#\Space #\Newline #\Tab #\Return))
                      (setf space t))
                     (t (when space (write-char #\Space out))
                        (setf space nil)
                        (write-char char out)))))))

(let ((file (second sb-ext:*posix-argv*)))
  (unless file
    (format *error-output* "usage: sbcl --script run.lisp FILE~%")
    (sb-ext:exit :code 2 :abort t))
  (handler-case (load file)
    (serious-condition (condition)
      ;; on a line of its own: SBCL may have begun one saying where FILE's form started
      (format *error-output* "~&~A: ~A~%" file (one-line (princ-to-string condition)))
      (finish-output *error-output*)
      (sb-ext:exit :code 1 :abort t))))
