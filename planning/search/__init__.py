"""The lazy graph search (theorem 2, eq. 10): its queue, visibility bound and A* heuristic."""
