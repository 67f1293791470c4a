//! The component library, reached by name.
