holo_add_library(material DEPS glm::glm)
