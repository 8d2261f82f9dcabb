//! Layer 1, the pipeline file (`pipelines/*.toml`, documented field by field in
//! `pipelines/README.md`), bottom up: [`keys`] (the sweep keys, an axis, dotted paths into the
//! settings tables), [`fields`] (`--set` overrides and where a field's error points), [`inputs`]
//! (the embedded data, the files a pipeline names, the limit curves), the sections
//! ([`settings`], [`wind_management`]), [`fleet`], [`file_values`] (sweep keys into the bridge
//! and vehicle files), [`sweep_axes`], the planning-time
//! [`safety`] checks, the declared [`uncertainty`] of the inputs, a sampling [`design`] over them, the
//! root [`search`] of the critical wind,
//! and [`format`]:
//! `Pipeline::from_source` on top.

pub mod design;
pub mod fields;
pub mod file_values;
pub mod fleet;
pub mod format;
pub mod inputs;
pub mod keys;
pub mod ladder;
pub mod safety;
pub mod search;
pub mod settings;
pub mod sweep_axes;
pub mod uncertainty;
pub mod wind_management;
pub mod year;
