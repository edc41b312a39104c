//! Enums named by words in manifests, flags and records (scenes, protocols, materials, frame
//! fields): `named_enum!` gives each one list of its names, from which come its text form, its
//! serde form, its clap values (`--scene single`) and the "expected one of" of every error.

/// `named_enum! { pub enum Name { Variant = "word", ... } }`: the enum with `ALL`, `NAMES`,
/// `name()`, `parse()`, `Display`, serde as the word, and `clap::ValueEnum`.
macro_rules! named_enum {
    ($(#[$meta:meta])* pub enum $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $name { $($(#[$vmeta])* $variant),+ }

        impl $name {
            /// Every variant, in the order of `NAMES`.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];
            /// The words, one per variant.
            pub const NAMES: &'static [&'static str] = &[$($text),+];
            pub const fn name(self) -> &'static str {
                match self { $($name::$variant => $text),+ }
            }
            pub fn parse(s: &str) -> Option<$name> {
                match s { $($text => Some($name::$variant),)+ _ => None }
            }
            /// "one of: a, b, c", for error messages.
            pub fn expected() -> String {
                format!("one of: {}", Self::NAMES.join(", "))
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = <std::borrow::Cow<'de, str> as serde::Deserialize>::deserialize(d)?;
                $name::parse(&s).ok_or_else(|| {
                    serde::de::Error::custom(format!("unknown {} `{s}`; expected {}", stringify!($name).to_lowercase(), $name::expected()))
                })
            }
        }

        impl clap::ValueEnum for $name {
            fn value_variants<'a>() -> &'a [Self] {
                Self::ALL
            }
            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(self.name()))
            }
        }
    };
}
pub(crate) use named_enum;

#[cfg(test)]
mod tests {
    named_enum! {
        /// A test enum.
        pub enum Fruit { Apple = "apple", GreenPear = "green_pear" }
    }

    #[test]
    fn one_list_gives_text_serde_and_clap() {
        assert_eq!(Fruit::NAMES, ["apple", "green_pear"]);
        for f in Fruit::ALL {
            assert_eq!(Fruit::parse(f.name()), Some(*f));
            let j = serde_json::to_string(f).unwrap();
            assert_eq!(j, format!("\"{}\"", f.name()));
            assert_eq!(serde_json::from_str::<Fruit>(&j).unwrap(), *f);
            let v = clap::ValueEnum::from_str(f.name(), false).unwrap();
            assert_eq!(*f, v);
        }
        let e = serde_json::from_str::<Fruit>("\"plum\"").unwrap_err();
        assert!(e.to_string().contains("one of: apple, green_pear"), "{e}");
        assert_eq!(Fruit::parse("plum"), None);
    }
}
