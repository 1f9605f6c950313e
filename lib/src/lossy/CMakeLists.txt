target_sources(lsvdag_lossy PRIVATE reference_counts.cpp leaf_similarity.cpp topology_hash.cpp
                              subtree_distance.cpp islands.cpp representatives.cpp lossy_pass.cpp
                              rate_distortion.cpp rate_distortion_budget.cpp exclusive_bytes.cpp
                              nearest_targets.cpp symmetric_classes.cpp ranks.cpp similarity_graph.cpp
                              markov_clustering.cpp)
