holo_add_library(core DEPS fmt::fmt Threads::Threads)
