//! Names by index, kept in one buffer.

use std::ops::Index;

/// A list of names held in one string, so that copying a large model's
/// element and bond names is two allocations rather than one per name.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Names {
    text: String,
    /// Where each name ends in `text`.
    ends: Vec<usize>,
}

impl Names {
    /// How many names there are.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// The `i`-th name, if there is one.
    pub fn get(&self, i: usize) -> Option<&str> {
        let end = *self.ends.get(i)?;
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        Some(&self.text[start..end])
    }

    /// The names in order.
    pub fn iter(&self) -> impl Iterator<Item = &str> {
        (0..self.len()).map(|i| &self[i])
    }
}

impl Index<usize> for Names {
    type Output = str;

    /// # Panics
    /// When `i` is not below [`Names::len`].
    fn index(&self, i: usize) -> &str {
        match self.get(i) {
            Some(name) => name,
            None => panic!("name {i} of {}", self.len()),
        }
    }
}

impl<'a> FromIterator<&'a str> for Names {
    fn from_iter<T: IntoIterator<Item = &'a str>>(names: T) -> Self {
        let mut list = Names::default();
        for name in names {
            list.text.push_str(name);
            list.ends.push(list.text.len());
        }
        list
    }
}

#[cfg(test)]
mod tests {
    use super::Names;

    #[test]
    fn names_come_back_by_index_and_in_order() {
        let names: Names = ["mass", "", "spring_1"].into_iter().collect();
        assert_eq!(names.len(), 3);
        assert_eq!(&names[0], "mass");
        assert_eq!(&names[1], "");
        assert_eq!(names.get(2), Some("spring_1"));
        assert_eq!(names.get(3), None);
        assert_eq!(names.iter().collect::<Vec<_>>(), ["mass", "", "spring_1"]);
        assert!(Names::default().is_empty());
    }
}
