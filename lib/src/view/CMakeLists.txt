target_sources(lsvdag PRIVATE view.cpp)
