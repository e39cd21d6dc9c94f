//! The two suspension groups of the vehicle (docs/model.md §3): the
//! element-to-group rule lives here, once.

use crate::error::{Error, Result};

/// A suspension group: every element of a group starts from the group's
/// linear reference (`[groups.A]`, `[groups.B]` of the config) and its
/// calibrated laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Group {
    /// Body–bogie (secondary) suspension, elements 1–4.
    A,
    /// Bogie–wheel (primary) suspension, elements 5–8.
    B,
}

impl Group {
    /// Both groups, A first.
    pub const ALL: [Group; 2] = [Group::A, Group::B];

    /// The group's name in files and on the command line (`A`, `B`).
    pub fn name(self) -> &'static str {
        match self {
            Group::A => "A",
            Group::B => "B",
        }
    }

    /// The group of element `index` (0-based, 0 = element 1): elements
    /// 1–4 are A, 5–8 are B.
    pub fn of_element(index: usize) -> Group {
        if index < 4 {
            Group::A
        } else {
            Group::B
        }
    }
}

impl std::fmt::Display for Group {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Group {
    type Err = Error;
    fn from_str(s: &str) -> Result<Group> {
        match s {
            "A" => Ok(Group::A),
            "B" => Ok(Group::B),
            _ => Err(Error::Spec(format!("unknown group `{s}`: expected A or B"))),
        }
    }
}

impl serde::Serialize for Group {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Group {
    /// `A` or `B`; anything else is refused with [`FromStr`](std::str::FromStr)'s message.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Group, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(|e: Error| serde::de::Error::custom(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_one_to_four_are_group_a() {
        let groups: Vec<Group> = (0..8).map(Group::of_element).collect();
        assert_eq!(groups, [Group::A, Group::A, Group::A, Group::A, Group::B, Group::B, Group::B, Group::B]);
        assert_eq!("B".parse::<Group>().unwrap(), Group::B);
        assert!("C".parse::<Group>().unwrap_err().to_string().contains("expected A or B"));
        assert_eq!(Group::ALL.map(Group::name), ["A", "B"]);
    }
}
