//! Rows shared between files: joints, markers, keywords, annotations, subjects, motions.

use super::*;
use std::collections::HashMap;

/// The id of the row `select` finds with `key`, else of the row `insert` adds with
/// `values` (counted under `table`): the importer's find-or-add of shared rows.
pub(super) fn find_or_insert<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    table: &'static str,
    select: &str,
    key: &[Value],
    insert: &str,
    values: &[Value],
) -> Result<i64> {
    let rows = e.query(select, key)?;
    if !rows.is_empty() {
        return rows.get(0, 0);
    }
    ctx.count(table, 1);
    insert_returning_id(e, insert, values)
}

pub(super) fn named_id<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    table: &'static str,
    name: &str,
) -> Result<i64> {
    let cache = match table {
        "joints" => &mut ctx.cache.joints,
        "markers" => &mut ctx.cache.markers,
        _ => return Err(Error::Import(format!("no name table {table}"))),
    };
    if let Some(&id) = cache.get(name) {
        return Ok(id);
    }
    // The dissertation names a marker's name `label` (Table 2.1), a joint's `name`.
    let column = if table == "markers" { "label" } else { "name" };
    let id = find_or_insert(
        e,
        ctx,
        table,
        &format!("SELECT id FROM {table} WHERE {column} = ?1"),
        &[name.into()],
        &format!("INSERT INTO {table} ({column}) VALUES (?1) RETURNING id"),
        &[name.into()],
    )?;
    let cache = match table {
        "joints" => &mut ctx.cache.joints,
        _ => &mut ctx.cache.markers,
    };
    cache.insert(name.to_owned(), id);
    Ok(id)
}

/// The id of the last keyword of `chain`, adding the missing ones (see
/// [`crate::import::keyword_chain`]); `ids` caches keyword → id across calls and `added`
/// counts the rows inserted.
pub(crate) fn keyword_chain_cached<E: Engine + ?Sized>(
    e: &mut E,
    ids: &mut HashMap<String, i64>,
    added: &mut u64,
    chain: &[(String, Option<String>)],
) -> Result<i64> {
    let mut last = None;
    for (k, parent) in chain {
        if let Some(&id) = ids.get(k) {
            last = Some(id);
            continue;
        }
        let rows = e.query(
            "SELECT id FROM keywords WHERE keyword = ?1",
            &[k.as_str().into()],
        )?;
        let id = if rows.is_empty() {
            let parent_id = match parent.as_ref().and_then(|p| ids.get(p)) {
                Some(&id) => Value::Integer(id),
                None => Value::Null,
            };
            let id = insert_returning_id(
                e,
                "INSERT INTO keywords (keyword, parent_id) VALUES (?1, ?2) RETURNING id",
                &[k.as_str().into(), parent_id],
            )?;
            *added += 1;
            id
        } else {
            rows.get(0, 0)?
        };
        ids.insert(k.clone(), id);
        last = Some(id);
    }
    last.ok_or_else(|| Error::Import("empty keyword chain".into()))
}

/// [`keyword_chain_cached`] with the import's cache and row counts.
pub(super) fn keyword_chain<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    chain: &[(String, Option<String>)],
) -> Result<i64> {
    let mut added = 0;
    let id = keyword_chain_cached(e, &mut ctx.cache.keywords, &mut added, chain)?;
    if added > 0 {
        ctx.count("keywords", added);
    }
    Ok(id)
}

pub(super) fn annotate<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    motion_id: i64,
    chain: &[(String, Option<String>)],
    frames: (usize, usize),
) -> Result<()> {
    let keyword_id = keyword_chain(e, ctx, chain)?;
    // One annotation per motion, keyword and span: a second file of the same take (the
    // C3D of an AMC) does not repeat it.
    let rows = e.query(
        "SELECT count(*) FROM annotations WHERE motion_id = ?1 AND keyword_id = ?2 \
         AND startframe = ?3 AND endframe = ?4",
        &[
            motion_id.into(),
            keyword_id.into(),
            (frames.0 as i64).into(),
            (frames.1 as i64).into(),
        ],
    )?;
    if rows.get::<i64>(0, 0)? > 0 {
        return Ok(());
    }
    e.execute(
        "INSERT INTO annotations (annotator, timestamp, startframe, endframe, motion_id, \
         keyword_id) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
        &[
            ctx.options.annotator.as_str().into(),
            ctx.options.timestamp.as_str().into(),
            (frames.0 as i64).into(),
            (frames.1 as i64).into(),
            motion_id.into(),
            keyword_id.into(),
        ],
    )?;
    ctx.count("annotations", 1);
    Ok(())
}

pub(super) fn actor_id<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    name: &str,
    d: &Demographics,
) -> Result<i64> {
    if let Some(&id) = ctx.cache.named.get(&("actors", name.to_owned())) {
        return Ok(id);
    }
    let rows = e.query("SELECT id FROM actors WHERE name = ?1", &[name.into()])?;
    let id = if rows.is_empty() {
        let id = insert_returning_id(
            e,
            "INSERT INTO actors (name, gender, height_cm, age_years) VALUES (?1, ?2, ?3, ?4) \
             RETURNING id",
            &[
                name.into(),
                d.gender.map_or(Value::Null, |g| Value::from(g.letter())),
                d.height_cm.map_or(Value::Null, Value::Real),
                d.age_years
                    .map_or(Value::Null, |a| Value::Integer(a.round() as i64)),
            ],
        )?;
        ctx.count("actors", 1);
        id
    } else {
        rows.get(0, 0)?
    };
    ctx.cache.named.insert(("actors", name.to_owned()), id);
    Ok(id)
}

pub(super) fn animal_id<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    name: &str,
    animal_type: &str,
) -> Result<i64> {
    if let Some(&id) = ctx.cache.named.get(&("animal", name.to_owned())) {
        return Ok(id);
    }
    let type_id = match ctx
        .cache
        .named
        .get(&("animal_type", animal_type.to_owned()))
    {
        Some(&id) => id,
        None => {
            let rows = e.query(
                "SELECT id FROM animal_type WHERE name = ?1",
                &[animal_type.into()],
            )?;
            let id = if rows.is_empty() {
                ctx.count("animal_type", 1);
                insert_returning_id(
                    e,
                    "INSERT INTO animal_type (name) VALUES (?1) RETURNING id",
                    &[animal_type.into()],
                )?
            } else {
                rows.get(0, 0)?
            };
            ctx.cache
                .named
                .insert(("animal_type", animal_type.to_owned()), id);
            id
        }
    };
    let rows = e.query("SELECT id FROM animal WHERE name = ?1", &[name.into()])?;
    let id = if rows.is_empty() {
        ctx.count("animal", 1);
        insert_returning_id(
            e,
            "INSERT INTO animal (name, type_id) VALUES (?1, ?2) RETURNING id",
            &[name.into(), type_id.into()],
        )?
    } else {
        rows.get(0, 0)?
    };
    ctx.cache.named.insert(("animal", name.to_owned()), id);
    Ok(id)
}

/// The motion row of a take (shared by all its files), created on first use, with its
/// subject and class annotation. Returns its id.
pub(super) fn motion_id<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    take: &TakeName,
    file_type: &str,
    path: &str,
) -> Result<i64> {
    let source = take
        .source
        .clone()
        .or_else(|| ctx.options.source.clone())
        .unwrap_or_else(|| {
            // The top folder of the path names the collection.
            path.split('/')
                .find(|p| !p.is_empty() && *p != "." && *p != "..")
                .filter(|p| p.len() < path.len())
                .unwrap_or("imported")
                .to_owned()
        });
    let key = (source.clone(), take.motion.clone());
    if let Some(&id) = ctx.cache.motions.get(&key) {
        return Ok(id);
    }
    let rows = e.query(
        "SELECT id FROM motion WHERE source = ?1 AND name = ?2",
        &[source.as_str().into(), take.motion.as_str().into()],
    )?;
    let id = if rows.is_empty() {
        let id = insert_returning_id(
            e,
            "INSERT INTO motion (name, file_type, source, path, synthesized) \
             VALUES (?1, ?2, ?3, ?4, ?5) RETURNING id",
            &[
                take.motion.as_str().into(),
                file_type.into(),
                source.as_str().into(),
                dir_of(path).into(),
                ctx.options.synthesized.into(),
            ],
        )?;
        ctx.count("motion", 1);
        id
    } else {
        rows.get(0, 0)?
    };
    ctx.cache.motions.insert(key, id);
    Ok(id)
}

pub(super) fn link_subject<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    motion: i64,
    subject: &str,
    demographics: &Demographics,
) -> Result<()> {
    let (table, id) = match ctx.options.subjects {
        Subjects::Human => ("actors_motion", actor_id(e, ctx, subject, demographics)?),
        Subjects::Quadruped => ("animal_motion", animal_id(e, ctx, subject, "dog")?),
    };
    let (sql_check, sql_insert) = match table {
        "actors_motion" => (
            "SELECT count(*) FROM actors_motion WHERE actors_id = ?1 AND motion_id = ?2",
            "INSERT INTO actors_motion (actors_id, motion_id) VALUES (?1, ?2)",
        ),
        _ => (
            "SELECT count(*) FROM animal_motion WHERE animal_id = ?1 AND motion_id = ?2",
            "INSERT INTO animal_motion (animal_id, motion_id) VALUES (?1, ?2)",
        ),
    };
    let n: i64 = e.query(sql_check, &[id.into(), motion.into()])?.get(0, 0)?;
    if n == 0 {
        e.execute(sql_insert, &[id.into(), motion.into()])?;
        ctx.count(table, 1);
    }
    Ok(())
}
