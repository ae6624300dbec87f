//! The water front: exact meniscus geometry, water loss, air entry and capillary forces
//! (paper 2.1; model.md sections 4 and 5).
