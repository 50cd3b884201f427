//! The state a loading keeps from one step to the next, registered for checkpoints by its
//! plugin ([`crate::schedule::SimBuilder::save_components`], `save_resource`, `save_state`):
//! the checkpoint stores each registered part by name, so a loading adds its state without
//! the checkpoint module knowing it.

use bevy_ecs::component::Mutable;
use bevy_ecs::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// A resource whose checkpointed state is not the resource itself (it holds entities, scratch
/// or what the scene determines).
pub trait Saved: Resource + Component<Mutability = Mutable> {
    /// What a checkpoint keeps.
    type State: Serialize + DeserializeOwned;
    /// The state to keep.
    fn save(&self) -> Self::State;
    /// Whether `state` fits this resource; [`Self::restore`] must not fail after it passed.
    ///
    /// # Errors
    /// What does not fit.
    fn check(&self, state: &Self::State) -> Result<(), String>;
    /// Overwrites the resource's state.
    fn restore(&mut self, state: Self::State);
}

/// One registered part: how to save it, check a saved copy against a rebuilt world, and
/// restore it.
#[derive(Clone, Copy)]
pub struct SavedPart {
    /// The part's name in the checkpoint (and in its error messages).
    pub name: &'static str,
    /// Encodes the part.
    pub save: fn(&mut World) -> Vec<u8>,
    /// Decodes a saved copy and checks it fits the world, writing nothing.
    pub check: fn(&mut World, &[u8]) -> Result<(), String>,
    /// Writes a saved copy (that passed `check`) into the world.
    pub restore: fn(&mut World, &[u8]),
}

/// The parts the plugins of a simulation registered, in registration order.
#[derive(Resource, Default, Clone)]
pub struct SavedParts(pub Vec<SavedPart>);

fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    postcard::to_allocvec(value).expect("checkpointed state serializes")
}

fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    postcard::from_bytes(bytes).map_err(|e| format!("unreadable: {e}"))
}

/// The components `C` of every entity, in entity order.
fn components<C: Component>(world: &mut World) -> Vec<(Entity, &C)> {
    let mut all: Vec<(Entity, &C)> = world.query::<(Entity, &C)>().iter(world).collect();
    all.sort_by_key(|(e, _)| *e);
    all
}

/// The part of the components `C`, one per entity in entity order.
pub fn components_part<C: Component<Mutability = Mutable> + Serialize + DeserializeOwned>(
    name: &'static str,
) -> SavedPart {
    fn save<C: Component + Serialize>(world: &mut World) -> Vec<u8> {
        let all: Vec<&C> = components::<C>(world).into_iter().map(|(_, c)| c).collect();
        encode(&all)
    }
    fn check<C: Component + DeserializeOwned>(
        world: &mut World,
        bytes: &[u8],
    ) -> Result<(), String> {
        let saved: Vec<C> = decode(bytes)?;
        let built = components::<C>(world).len();
        if saved.len() == built {
            Ok(())
        } else {
            Err(format!("{} saved, the scene makes {built}", saved.len()))
        }
    }
    fn restore<C: Component<Mutability = Mutable> + DeserializeOwned>(
        world: &mut World,
        bytes: &[u8],
    ) {
        let saved: Vec<C> = decode(bytes).expect("checked");
        let mut q = world.query::<(Entity, &mut C)>();
        let mut all: Vec<_> = q.iter_mut(world).collect();
        all.sort_by_key(|(e, _)| *e);
        for ((_, c), s) in all.iter_mut().zip(saved) {
            **c = s;
        }
    }
    SavedPart {
        name,
        save: save::<C>,
        check: check::<C>,
        restore: restore::<C>,
    }
}

/// The part of the resource `R`, saved whole (or its absence).
pub fn resource_part<R: Resource + Serialize + DeserializeOwned>(name: &'static str) -> SavedPart {
    fn save<R: Resource + Serialize>(world: &mut World) -> Vec<u8> {
        encode(&world.get_resource::<R>())
    }
    fn check<R: Resource + DeserializeOwned>(
        world: &mut World,
        bytes: &[u8],
    ) -> Result<(), String> {
        let saved: Option<R> = decode(bytes)?;
        if saved.is_some() == world.contains_resource::<R>() {
            Ok(())
        } else {
            Err("saved where the scene makes none, or the other way round".into())
        }
    }
    fn restore<R: Resource + DeserializeOwned>(world: &mut World, bytes: &[u8]) {
        if let Some(r) = decode::<Option<R>>(bytes).expect("checked") {
            world.insert_resource(r);
        }
    }
    SavedPart {
        name,
        save: save::<R>,
        check: check::<R>,
        restore: restore::<R>,
    }
}

/// The part of the [`Saved`] resource `R`.
pub fn state_part<R: Saved>(name: &'static str) -> SavedPart {
    fn save<R: Saved>(world: &mut World) -> Vec<u8> {
        encode(&world.get_resource::<R>().map(R::save))
    }
    fn check<R: Saved>(world: &mut World, bytes: &[u8]) -> Result<(), String> {
        let saved: Option<R::State> = decode(bytes)?;
        match (saved, world.get_resource::<R>()) {
            (Some(s), Some(r)) => r.check(&s),
            (None, None) => Ok(()),
            _ => Err("saved where the scene makes none, or the other way round".into()),
        }
    }
    fn restore<R: Saved>(world: &mut World, bytes: &[u8]) {
        if let Some(s) = decode::<Option<R::State>>(bytes).expect("checked") {
            world.resource_mut::<R>().restore(s);
        }
    }
    SavedPart {
        name,
        save: save::<R>,
        check: check::<R>,
        restore: restore::<R>,
    }
}
