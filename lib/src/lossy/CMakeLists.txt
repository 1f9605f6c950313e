target_sources(lsvdag PRIVATE reference_counts.cpp leaf_similarity.cpp)
