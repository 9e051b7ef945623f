<?xml version="1.0" encoding="UTF-8"?>
<model id="book" name="Book" class="book" tags="indoor">
  <mesh file="meshes/book.spm"/>
  <slot name="cover" target="book_cover"/>
  <slot name="pages" tags="paper"/>
</model>
