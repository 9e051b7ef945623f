/*
 * xml.c - safe XML reading and RelaxNG validation with libxml2.
 *
 * Safety: documents are parsed from memory that we read ourselves, with
 * XML_PARSE_NONET, without XML_PARSE_NOENT (no entity substitution), without
 * DTD loading or validation, and with an external entity loader that refuses
 * everything.  A document that has a DOCTYPE at all is refused, so no entity
 * can be declared.  Every error is reported as file:line: message.
 */
#define _GNU_SOURCE /* memmem */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/parser.h>
#include <libxml/relaxng.h>
#include <libxml/xmlerror.h>

#include "base/internal.h"

struct sp__schema_entry {
    const char *name;
    const char *text;
};
extern const struct sp__schema_entry sp__schemas[];

static pthread_once_t init_once = PTHREAD_ONCE_INIT;
static pthread_mutex_t schema_lock = PTHREAD_MUTEX_INITIALIZER;

typedef struct compiled_schema {
    const char *name;
    xmlRelaxNGPtr rng;
} compiled_schema;
static compiled_schema schema_cache[16];
static size_t schema_cache_count;

static xmlParserInputPtr refuse_entity_loader(const char *url, const char *id,
                                              xmlParserCtxtPtr ctxt)
{
    (void)url;
    (void)id;
    (void)ctxt;
    return NULL;
}

static void library_init(void)
{
    xmlInitParser();
    xmlSetExternalEntityLoader(refuse_entity_loader);
    atexit(sp__xml_cleanup);
}

typedef struct error_sink {
    sp_diagnostics *diag;
    const char *path;
    int count;
} error_sink;

static void structured_error(void *ctx, xmlErrorPtr err)
{
    error_sink *sink = ctx;
    if (!err || err->level == XML_ERR_WARNING)
        return;
    char *msg = sp__strdup(err->message ? err->message : "XML error");
    if (!msg)
        return;
    size_t n = strlen(msg);
    while (n && (msg[n - 1] == '\n' || msg[n - 1] == ' '))
        msg[--n] = '\0';
    sp__diag_addf(sink->diag, sink->path, err->line, "%s", msg);
    sink->count++;
    free(msg);
}

struct _xmlDoc *sp__xml_read_memory(const char *data, size_t len,
                                    const char *name, sp_diagnostics *diag)
{
    pthread_once(&init_once, library_init);
    if (len > (size_t)1 << 30) {
        sp__diag_addf(diag, name, 0, "file too large for an XML document");
        return NULL;
    }
    error_sink sink = {diag, name, 0};
    xmlParserCtxtPtr ctxt = xmlNewParserCtxt();
    if (!ctxt) {
        sp__diag_addf(diag, name, 0, "out of memory");
        return NULL;
    }
    xmlSetStructuredErrorFunc(&sink, structured_error);
    xmlDocPtr doc = xmlCtxtReadMemory(ctxt, data, (int)len, NULL, "UTF-8",
                                      XML_PARSE_NONET | XML_PARSE_NOERROR |
                                          XML_PARSE_NOWARNING);
    xmlSetStructuredErrorFunc(NULL, NULL);
    int wellformed = ctxt->wellFormed;
    xmlFreeParserCtxt(ctxt);
    if (doc && !wellformed) {
        xmlFreeDoc(doc);
        doc = NULL;
    }
    if (!doc) {
        if (sink.count == 0)
            sp__diag_addf(diag, name, 0, "not a well-formed XML document");
        return NULL;
    }
    if (doc->intSubset || doc->extSubset) {
        /* libxml2 keeps no line for the DTD node: find it in the text. */
        int line = 0;
        const char *at = memmem(data, len, "<!DOCTYPE", 9);
        if (at) {
            line = 1;
            for (const char *c = data; c < at; c++)
                line += *c == '\n';
        }
        sp__diag_addf(diag, name, line,
                      "a DOCTYPE is not allowed (no DTDs or entity declarations)");
        xmlFreeDoc(doc);
        return NULL;
    }
    if (!xmlDocGetRootElement(doc)) {
        sp__diag_addf(diag, name, 0, "the document has no root element");
        xmlFreeDoc(doc);
        return NULL;
    }
    return doc;
}

struct _xmlDoc *sp__xml_read(const char *path, sp_diagnostics *diag)
{
    char *data;
    size_t len;
    if (sp__read_file(path, &data, &len) != SP_OK) {
        sp__diag_addf(diag, path, 0, "cannot read the file");
        return NULL;
    }
    xmlDocPtr doc = sp__xml_read_memory(data, len, path, diag);
    free(data);
    return doc;
}

void sp__xml_free(struct _xmlDoc *doc)
{
    if (doc)
        xmlFreeDoc(doc);
}

const char *sp__schema_text(const char *name)
{
    for (const struct sp__schema_entry *e = sp__schemas; e->name; e++)
        if (strcmp(e->name, name) == 0)
            return e->text;
    return NULL;
}

static xmlRelaxNGPtr compiled(const char *name)
{
    xmlRelaxNGPtr rng = NULL;
    pthread_mutex_lock(&schema_lock);
    for (size_t i = 0; i < schema_cache_count; i++)
        if (strcmp(schema_cache[i].name, name) == 0) {
            rng = schema_cache[i].rng;
            goto done;
        }
    const char *text = sp__schema_text(name);
    if (!text || schema_cache_count == sizeof schema_cache / sizeof *schema_cache)
        goto done;
    xmlRelaxNGParserCtxtPtr pc =
        xmlRelaxNGNewMemParserCtxt(text, (int)strlen(text));
    if (!pc)
        goto done;
    rng = xmlRelaxNGParse(pc);
    xmlRelaxNGFreeParserCtxt(pc);
    if (rng) {
        schema_cache[schema_cache_count].name = name;
        schema_cache[schema_cache_count].rng = rng;
        schema_cache_count++;
    }
done:
    pthread_mutex_unlock(&schema_lock);
    return rng;
}

int sp__xml_validate(struct _xmlDoc *doc, const char *schema,
                     const char *path, sp_diagnostics *diag)
{
    pthread_once(&init_once, library_init);
    xmlRelaxNGPtr rng = compiled(schema);
    if (!rng) {
        sp__diag_addf(diag, path, 0, "internal error: schema '%s' unavailable",
                      schema);
        return -1;
    }
    xmlRelaxNGValidCtxtPtr vc = xmlRelaxNGNewValidCtxt(rng);
    if (!vc) {
        sp__diag_addf(diag, path, 0, "out of memory");
        return -1;
    }
    error_sink sink = {diag, path, 0};
    xmlRelaxNGSetValidStructuredErrors(vc, structured_error, &sink);
    int rc = xmlRelaxNGValidateDoc(vc, doc);
    xmlRelaxNGFreeValidCtxt(vc);
    if (rc != 0 && sink.count == 0)
        sp__diag_addf(diag, path, 0, "the document does not match the %s schema",
                      schema);
    return rc == 0 ? 0 : -1;
}

void sp__xml_cleanup(void)
{
    pthread_mutex_lock(&schema_lock);
    for (size_t i = 0; i < schema_cache_count; i++)
        xmlRelaxNGFree(schema_cache[i].rng);
    schema_cache_count = 0;
    pthread_mutex_unlock(&schema_lock);
}

char *sp__xml_attr(struct _xmlNode *node, const char *name)
{
    xmlChar *v = xmlGetProp(node, (const xmlChar *)name);
    if (!v)
        return NULL;
    char *r = sp__strdup((const char *)v);
    xmlFree(v);
    return r;
}

int sp__xml_line(struct _xmlNode *node)
{
    long l = node ? xmlGetLineNo(node) : 0;
    return l > 0 && l < 0x7fffffff ? (int)l : 0;
}

struct _xmlNode *sp__xml_first_child(struct _xmlNode *node)
{
    xmlNodePtr c = node ? node->children : NULL;
    while (c && c->type != XML_ELEMENT_NODE)
        c = c->next;
    return c;
}

struct _xmlNode *sp__xml_next(struct _xmlNode *node)
{
    xmlNodePtr c = node ? node->next : NULL;
    while (c && c->type != XML_ELEMENT_NODE)
        c = c->next;
    return c;
}

int sp__xml_is(struct _xmlNode *node, const char *name)
{
    return node && node->type == XML_ELEMENT_NODE &&
           strcmp((const char *)node->name, name) == 0;
}

const char *sp__xml_name(struct _xmlNode *node)
{
    return node ? (const char *)node->name : "";
}

struct _xmlNode *sp__xml_root(struct _xmlDoc *doc)
{
    return xmlDocGetRootElement(doc);
}
