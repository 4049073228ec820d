//! Insertion: fills a box region with spheres or clumps without initial overlaps.
