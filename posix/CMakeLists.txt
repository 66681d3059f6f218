# The operating system once: file descriptors, read results, pseudo-terminals, child processes
# (and one fed and drained through pipes), a temporary directory, a raw tty, descriptor I/O, epoll,
# eventfd, timerfd, signalfd, a wait for one of two descriptors, the FIFO priority, the stop
# signals, CAN link information, systemd notifications, errno text, a file written
# atomically. Used by gateway/, calib/, config/ (the settings file), bench/ and the tests; never
# by protocol/ or model/.
gyrogate_library(posix DEPS gyrogate_base)
