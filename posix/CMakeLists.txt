# The operating system once: file descriptors, read results, pseudo-terminals, child processes
# (and one fed and drained through pipes), a temporary directory, a raw tty, descriptor I/O, the
# stop signals, CAN link information, systemd notifications, errno text. Used by gateway/, calib/, config/ (errno text), bench/ and the tests; never by
# protocol/ or model/.
gyrogate_library(posix DEPS gyrogate_base)
