//! PostgreSQL beyond one table and one machine (feature `postgres`): the big data tables
//! declaratively partitioned by file id, and some of those partitions on other servers
//! through PostgreSQL's own `postgres_fdw` (foreign partitions).
//!
//! - [`partition_by_file`] turns the data tables of a fresh schema ([`PARTITIONED`]: one
//!   row per frame × channel, keyed `(<format>_file_id, frame, …)`) into tables `PARTITION BY HASH
//!   (<format>_file_id)` with `n` partitions `<table>_p<r>`, keeping their key, foreign keys,
//!   checks and indexes. A file's rows stay together in one partition; the queries and the
//!   importer do not change.
//! - [`attach_remote_partitions`] moves the partitions of some remainders to another
//!   server: there a plain table with the same columns and key, here a foreign table that
//!   is the partition. PostgreSQL 15 allows no unique index and no foreign key on a
//!   partitioned table with a foreign partition, so the parent's key and foreign keys are
//!   dropped: each partition's own key keeps `(<format>_file_id, frame, …)` unique (the partition
//!   key is part of it), and the importer writes only rows of files it just inserted.
//!
//! Both need empty tables (set them up before importing) and run in the current schema.

use postgres::Client;

use crate::error::{Error, Result};
use crate::postgres::PgEngine;

/// The tables partitioned by their file key (`amc_file_id`, …): the per-frame data of each sensor family.
pub const PARTITIONED: &[&str] = &["amc_data", "bvh_data", "c3d_data", "xsens_data", "imu_data"];

fn batch(c: &mut Client, sql: &str) -> Result<()> {
    c.batch_execute(sql)
        .map_err(|e| Error::sql(e.to_string(), sql))
}

fn strings(
    c: &mut Client,
    sql: &str,
    params: &[&(dyn postgres::types::ToSql + Sync)],
) -> Result<Vec<String>> {
    let rows = c
        .query(sql, params)
        .map_err(|e| Error::sql(e.to_string(), sql))?;
    Ok(rows.iter().map(|r| r.get::<_, String>(0)).collect())
}

fn empty(c: &mut Client, table: &str) -> Result<()> {
    let sql = format!("SELECT EXISTS (SELECT 1 FROM {table})");
    let any: bool = c
        .query_one(&sql, &[])
        .map_err(|e| Error::sql(e.to_string(), &sql))?
        .get(0);
    if any {
        return Err(Error::sql(
            format!("{table} already holds rows: partition the tables before importing"),
            &sql,
        ));
    }
    Ok(())
}

/// Whether `table` in the current schema is partitioned.
pub fn is_partitioned(e: &mut PgEngine, table: &str) -> Result<bool> {
    let sql = "SELECT EXISTS (SELECT 1 FROM pg_partitioned_table p JOIN pg_class c ON c.oid = p.partrelid \
               WHERE c.relname = $1 AND c.relnamespace = CAST(current_schema() AS regnamespace))";
    let c = e.client_mut();
    Ok(c.query_one(sql, &[&table])
        .map_err(|er| Error::sql(er.to_string(), sql))?
        .get(0))
}

/// Partitions each empty table of [`PARTITIONED`] into `partitions` hash partitions on
/// their file key (`<table>_p0` …), with the key, foreign keys, checks, defaults and indexes it
/// had. A table already partitioned is left alone.
pub fn partition_by_file(e: &mut PgEngine, partitions: u32) -> Result<()> {
    if !(1..=256).contains(&partitions) {
        return Err(Error::sql(
            format!("{partitions} partitions: 1 to 256"),
            "partition_by_file",
        ));
    }
    for &t in PARTITIONED {
        if is_partitioned(e, t)? {
            continue;
        }
        let c = e.client_mut();
        empty(c, t)?;
        // The constraints to carry over, as PostgreSQL writes them.
        let keys = strings(
            c,
            "SELECT pg_get_constraintdef(oid) FROM pg_constraint WHERE conrelid = CAST(CAST($1 AS text) AS regclass) \
             AND contype IN ('p', 'f') ORDER BY contype DESC, conname",
            &[&t],
        )?;
        let indexes = strings(
            c,
            "SELECT indexdef FROM pg_indexes WHERE schemaname = current_schema() AND tablename = $1 \
             AND indexname NOT IN (SELECT conname FROM pg_constraint WHERE conrelid = CAST(CAST($1 AS text) AS regclass)) \
             ORDER BY indexname",
            &[&t],
        )?;
        let mut sql = format!(
            "ALTER TABLE {t} RENAME TO {t}_unpartitioned;\n\
             CREATE TABLE {t} (LIKE {t}_unpartitioned INCLUDING DEFAULTS INCLUDING CONSTRAINTS) PARTITION BY HASH ({key});\n",
            key = t.replace("_data", "_file_id")
        );
        for k in &keys {
            sql.push_str(&format!("ALTER TABLE {t} ADD {k};\n"));
        }
        for r in 0..partitions {
            sql.push_str(&format!("CREATE TABLE {t}_p{r} PARTITION OF {t} FOR VALUES WITH (MODULUS {partitions}, REMAINDER {r});\n"));
        }
        sql.push_str(&format!("DROP TABLE {t}_unpartitioned;\n"));
        for i in &indexes {
            sql.push_str(i);
            sql.push_str(";\n");
        }
        batch(c, &format!("BEGIN;\n{sql}COMMIT;"))?;
    }
    Ok(())
}

/// Where the remote partitions live: a server reachable from the local one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemoteServer {
    /// The name of the foreign server here (`shard2`).
    pub name: String,
    /// Host and port as the local server reaches it.
    pub host: String,
    /// Port.
    pub port: u16,
    /// Database there.
    pub dbname: String,
    /// User there.
    pub user: String,
    /// The schema there that holds the partitions (created if missing).
    pub schema: String,
}

/// Moves the (empty) partitions `remainders` of every table of [`PARTITIONED`] to
/// `remote`: creates there `<table>_p<r>` with the same columns and key (`remote_db` is a
/// connection to that server), and here replaces the local partition by a foreign table
/// over it (`postgres_fdw`). The parents' keys and foreign keys are dropped (see the
/// module docs). Call [`partition_by_file`] first.
pub fn attach_remote_partitions(
    e: &mut PgEngine,
    remote_db: &mut PgEngine,
    remote: &RemoteServer,
    remainders: &[u32],
) -> Result<()> {
    let RemoteServer {
        name,
        host,
        port,
        dbname,
        user,
        schema,
    } = remote;
    batch(
        e.client_mut(),
        &format!(
            "CREATE EXTENSION IF NOT EXISTS postgres_fdw;\n\
             CREATE SERVER IF NOT EXISTS {name} FOREIGN DATA WRAPPER postgres_fdw OPTIONS (host '{host}', port '{port}', dbname '{dbname}');\n\
             CREATE USER MAPPING IF NOT EXISTS FOR CURRENT_USER SERVER {name} OPTIONS (user '{user}');"
        ),
    )?;
    batch(
        remote_db.client_mut(),
        &format!("CREATE SCHEMA IF NOT EXISTS {schema}"),
    )?;
    for &t in PARTITIONED {
        if !is_partitioned(e, t)? {
            return Err(Error::sql(
                format!("{t} is not partitioned: call partition_by_file first"),
                "attach_remote_partitions",
            ));
        }
        let c = e.client_mut();
        let modulus: i32 = {
            let sql =
                "SELECT count(*)::int FROM pg_inherits WHERE inhparent = CAST(CAST($1 AS text) AS regclass)";
            c.query_one(sql, &[&t])
                .map_err(|er| Error::sql(er.to_string(), sql))?
                .get(0)
        };
        // The columns and the key, for the remote table.
        let columns = strings(
            c,
            "SELECT quote_ident(attname) || ' ' || format_type(atttypid, atttypmod) || CASE WHEN attnotnull THEN ' NOT NULL' ELSE '' END \
             FROM pg_attribute WHERE attrelid = CAST(CAST($1 AS text) AS regclass) AND attnum > 0 AND NOT attisdropped ORDER BY attnum",
            &[&t],
        )?;
        let key = strings(
            c,
            "SELECT pg_get_constraintdef(oid) FROM pg_constraint WHERE conrelid = CAST(CAST($1 AS text) AS regclass) AND contype = 'p'",
            &[&t],
        )?;
        let dropped = strings(
            c,
            "SELECT conname FROM pg_constraint WHERE conrelid = CAST(CAST($1 AS text) AS regclass) AND contype IN ('p', 'f', 'u')",
            &[&t],
        )?;
        let unique = strings(
            c,
            "SELECT indexname FROM pg_indexes WHERE schemaname = current_schema() AND tablename = $1 AND indexdef LIKE 'CREATE UNIQUE%' \
             AND indexname NOT IN (SELECT conname FROM pg_constraint WHERE conrelid = CAST(CAST($1 AS text) AS regclass))",
            &[&t],
        )?;
        let mut local = String::from("BEGIN;\n");
        for d in &dropped {
            local.push_str(&format!("ALTER TABLE {t} DROP CONSTRAINT {d};\n"));
        }
        for u in &unique {
            local.push_str(&format!("DROP INDEX {u};\n"));
        }
        let mut there = String::new();
        for &r in remainders {
            if r >= modulus as u32 {
                return Err(Error::sql(
                    format!("{t}: remainder {r} of {modulus} partitions"),
                    "attach_remote_partitions",
                ));
            }
            empty(c, &format!("{t}_p{r}"))?;
            let mut cols = columns.clone();
            cols.extend(key.iter().cloned());
            there.push_str(&format!(
                "CREATE TABLE IF NOT EXISTS {schema}.{t}_p{r} ({});\n",
                cols.join(", ")
            ));
            local.push_str(&format!(
                "DROP TABLE {t}_p{r};\n\
                 CREATE FOREIGN TABLE {t}_p{r} PARTITION OF {t} FOR VALUES WITH (MODULUS {modulus}, REMAINDER {r}) \
                 SERVER {name} OPTIONS (schema_name '{schema}', table_name '{t}_p{r}');\n"
            ));
        }
        local.push_str("COMMIT;");
        batch(remote_db.client_mut(), &there)?;
        batch(e.client_mut(), &local)?;
    }
    Ok(())
}
